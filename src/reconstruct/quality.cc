#include "gaitlift/reconstruct/quality.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "gaitlift/core/text.h"
#include "gaitlift/core/units.h"

namespace gaitlift::reconstruct {
namespace {

bool Seen(const Eigen::Vector2d& p) { return !std::isnan(p.x()); }

constexpr double kMediansPerOutlier = 3.0;
constexpr double kReferenceDiagonalPx = 800.0;  // A 640x480 image.

// The q-quantile of v (v reordered); NaN when empty.
double Quantile(std::vector<double>* v, double q) {
  if (v->empty()) return kNaN;
  const size_t k = std::min(v->size() - 1, static_cast<size_t>(q * static_cast<double>(v->size())));
  std::nth_element(v->begin(), v->begin() + static_cast<long>(k), v->end());
  return (*v)[k];
}

// A person's legs fill a box this tall in a frame: the legs' points seen.
bool LegBox(const std::array<Eigen::Vector2d, kNumJoints>& row, Eigen::Vector2d* centre, double* size) {
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY), sum(0, 0);
  int n = 0;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const LegJoints lj = LegOf(side);
    for (Joint j : {lj.hip, lj.knee, lj.ankle}) {
      const Eigen::Vector2d& p = row[JointIndex(j)];
      if (!Seen(p)) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      sum += p;
      ++n;
    }
  }
  if (n < 3) return false;
  *centre = sum / n;
  *size = std::max(hi.y() - lo.y(), (hi - lo).norm() * 0.5);
  return *size > 0;
}

// Frame f's time in seconds; 30 fps where the input had none.
double TimeAt(const std::vector<double>& times_s, size_t f) {
  return f < times_s.size() && std::isfinite(times_s[f]) ? times_s[f] : static_cast<double>(f) / 30.0;
}

// Frame f's forward axis in the plane the hips face (the hips' left x up);
// false where the hips give none.
bool HipsForward(const JointTrajectories3d& joints, size_t f, Eigen::Vector3d* fwd) {
  Eigen::Vector3d left = joints.at(f, Joint::kLHip) - joints.at(f, Joint::kRHip);
  left.y() = 0;
  if (!left.allFinite() || left.norm() < 1e-9) return false;
  *fwd = left.normalized().cross(Eigen::Vector3d::UnitY());
  return true;
}

// A limb's angle from the vertical in that plane, forwards positive.
double SagittalAngle(const Eigen::Vector3d& v, const Eigen::Vector3d& fwd) { return std::atan2(v.dot(fwd), -v.y()); }

// The share of frames in which a knee bends forwards by more than 15
// degrees: thigh and shank angles from the vertical in the plane the hips
// face.
double KneeForwardFraction(const JointTrajectories3d& joints) {
  const double limit = DegToRad(-15.0);
  size_t frames = 0, forward = 0;
  Eigen::Vector3d fwd;
  for (size_t f = 0; f < joints.num_frames(); ++f) {
    if (!HipsForward(joints, f, &fwd)) continue;
    bool counted = false, bent = false;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      const Eigen::Vector3d thigh = joints.at(f, lj.knee) - joints.at(f, lj.hip);
      const Eigen::Vector3d shank = joints.at(f, lj.ankle) - joints.at(f, lj.knee);
      if (!thigh.allFinite() || !shank.allFinite()) continue;
      counted = true;
      bent = bent || std::remainder(SagittalAngle(thigh, fwd) - SagittalAngle(shank, fwd), 2 * M_PI) < limit;
    }
    frames += counted;
    forward += bent;
  }
  return frames ? static_cast<double>(forward) / static_cast<double>(frames) : 0.0;
}

// The correlation of the two thighs' angles from the vertical in the plane
// the hips face over the frames that have both, where those span at least
// min_s: a walker's thighs swing in turn. NaN where they span less (too
// short to tell) or do not move at all.
double ThighCorrelation(const JointTrajectories3d& joints, double min_s) {
  std::vector<double> left, right;
  double first_s = kNaN, last_s = kNaN;
  Eigen::Vector3d fwd;
  for (size_t f = 0; f < joints.num_frames(); ++f) {
    if (!HipsForward(joints, f, &fwd)) continue;
    const Eigen::Vector3d l = joints.at(f, Joint::kLKnee) - joints.at(f, Joint::kLHip);
    const Eigen::Vector3d r = joints.at(f, Joint::kRKnee) - joints.at(f, Joint::kRHip);
    if (!l.allFinite() || !r.allFinite()) continue;
    left.push_back(SagittalAngle(l, fwd));
    right.push_back(SagittalAngle(r, fwd));
    if (std::isnan(first_s)) first_s = TimeAt(joints.times_s, f);
    last_s = TimeAt(joints.times_s, f);
  }
  if (left.size() < 3 || !(last_s - first_s >= min_s)) return kNaN;
  const auto n = static_cast<Eigen::Index>(left.size());
  const Eigen::ArrayXd a = Eigen::Map<const Eigen::ArrayXd>(left.data(), n);
  const Eigen::ArrayXd b = Eigen::Map<const Eigen::ArrayXd>(right.data(), n);
  const Eigen::ArrayXd da = a - a.mean(), db = b - b.mean();
  const double saa = da.square().sum(), sbb = db.square().sum();
  return saa > 0 && sbb > 0 ? (da * db).sum() / std::sqrt(saa * sbb) : kNaN;
}

}  // namespace

Status QualityOptions::Validate() const {
  if (!(max_outlier_fraction > 0 && max_outlier_fraction <= 1)) return InvalidArgument("quality: outlier fraction must be in (0, 1]");
  if (!(max_rms_px > 0) || !std::isfinite(max_rms_px)) return InvalidArgument("quality: RMS threshold must be > 0");
  if (!(max_leg_ratio > 1) || !std::isfinite(max_leg_ratio)) return InvalidArgument("quality: leg ratio threshold must be > 1");
  if (!(min_seen_fraction >= 0 && min_seen_fraction <= 1)) {
    return InvalidArgument("quality: seen fraction must be in [0, 1]");
  }
  if (!(max_knee_forward_fraction >= 0 && max_knee_forward_fraction <= 1)) {
    return InvalidArgument("quality: knee-forward fraction must be in [0, 1]");
  }
  if (!(max_thigh_correlation >= -1 && max_thigh_correlation <= 1) || !(min_swing_s >= 0)) {
    return InvalidArgument("quality: thigh correlation must be in [-1, 1] and its span >= 0 s");
  }
  return Status::Ok();
}

std::string QualityReport::Summary() const {
  std::string s = "quality: " + std::to_string(outliers) + " of " + std::to_string(points) + " points further than " +
                  FormatFixed(outlier_px, 1) + " px from the fit, RMS over all " + FormatFixed(rms_all_px, 2) +
                  " px, left/right legs " + FormatFixed(std::max(thigh_ratio, shank_ratio), 2) + "x" +
                  (expected ? ", " + FormatFixed(100.0 * points / expected, 0) + " % of the leg points seen" : "") +
                  (knee_forward_fraction > 0 ? ", knees bent forwards in " +
                                                   FormatFixed(100.0 * knee_forward_fraction, 0) + " % of the frames"
                                             : "") +
                  (iteration_limit ? ", a solve stopped at its iteration limit" : "");
  s += passed() ? "; a walking person" : "; NOT a walking person";
  return s;
}

QualityReport MeasureQuality(const JointTrajectories3d& joints,
                             const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels,
                             const camera::CameraModel& camera, double noise_px, double outlier_px,
                             bool iteration_limit, const QualityOptions& o) {
  QualityReport q;
  q.outlier_px = outlier_px;
  q.iteration_limit = iteration_limit;
  const Eigen::Matrix3d& R = camera.cam_from_world_rotation;
  const Eigen::Vector3d& t = camera.cam_from_world_translation_m;
  auto project = [&](const Eigen::Vector3d& p, Eigen::Vector2d* px, double* depth) {
    const Eigen::Vector3d c = R * p + t;
    if (!(c.z() > 1e-6)) return false;
    *px = Eigen::Vector2d(camera.fx_px * c.x() / c.z() + camera.cx_px, camera.fy_px * c.y() / c.z() + camera.cy_px);
    *depth = c.z();
    return true;
  };
  double sum2 = 0;
  std::vector<double> residuals;
  // Each leg's limbs, apparent length (pixels times depth over focal length) per frame.
  std::vector<double> limb[2][2];
  const size_t n = std::min(joints.num_frames(), pixels.size());
  q.frames = n;
  const bool sized = camera.image_width_px > 0 && camera.image_height_px > 0;  // Else "outside" is not measured.
  for (size_t f = 0; f < n; ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (!joints.has_joint[j] || j == JointIndex(Joint::kMidHip)) continue;
      ++q.expected;
      if (!Seen(pixels[f][j])) continue;
      const Eigen::Vector3d& p = joints.positions[f][j];
      Eigen::Vector2d px;
      double depth = 0;
      ++q.points;
      // A point the fit puts behind the camera is as far off as it gets.
      const double e2 = p.array().isNaN().any() || !project(p, &px, &depth) ? 1e12 : (px - pixels[f][j]).squaredNorm();
      sum2 += std::min(e2, 1e12);
      residuals.push_back(std::sqrt(e2));
    }
    bool unseen = false, outside = false;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const int a = JointIndex(LegOf(side).ankle);
      if (!joints.has_joint[a] || Seen(pixels[f][a])) continue;
      unseen = true;
      Eigen::Vector2d px;
      double depth = 0;
      outside = outside ||
                (sized && (!project(joints.positions[f][a], &px, &depth) || !(px.x() >= 0) ||
                           !(px.x() < camera.image_width_px) || !(px.y() >= 0) || !(px.y() < camera.image_height_px)));
    }
    q.frames_ankle_unseen += unseen;
    q.frames_ankle_outside += outside;
    Eigen::Vector2d mid_px;
    double depth = 0;
    if (!joints.has_joint[JointIndex(Joint::kMidHip)] || !project(joints.at(f, Joint::kMidHip), &mid_px, &depth)) continue;
    for (int side = 0; side < 2; ++side) {
      const LegJoints lj = LegOf(static_cast<Side>(side));
      const Joint ends[2][2] = {{lj.hip, lj.knee}, {lj.knee, lj.ankle}};
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d& a = pixels[f][JointIndex(ends[k][0])];
        const Eigen::Vector2d& b = pixels[f][JointIndex(ends[k][1])];
        if (Seen(a) && Seen(b)) limb[side][k].push_back((a - b).norm() * depth / camera.fx_px);
      }
    }
  }
  q.rms_all_px = q.points ? std::sqrt(sum2 / static_cast<double>(q.points)) : 0.0;
  // Tracks noisier than --noise-px says (a 4 px detector with the default 1)
  // are not outliers for it: the distance grows to three times the median
  // residual (for Gaussian noise, the median is 1.18 sigma), and what is
  // far from the fit everywhere shows in the RMS instead.
  if (!residuals.empty()) {
    std::vector<double> r = residuals;
    q.outlier_px = std::max(outlier_px, kMediansPerOutlier * Quantile(&r, 0.5));
  }
  for (double e : residuals) q.outliers += e > q.outlier_px;
  // The long end of each limb's apparent lengths (broadside, straight),
  // left against right, where both were seen often enough to tell.
  double ratio[2] = {1.0, 1.0};
  for (int k = 0; k < 2; ++k) {
    if (limb[0][k].size() < 10 || limb[1][k].size() < 10) continue;
    const double l = Quantile(&limb[0][k], 0.9), r = Quantile(&limb[1][k], 0.9);
    if (l > 0 && r > 0) ratio[k] = std::max(l / r, r / l);
  }
  q.thigh_ratio = ratio[0];
  q.shank_ratio = ratio[1];
  q.knee_forward_fraction = KneeForwardFraction(joints);
  q.thigh_correlation = ThighCorrelation(joints, o.min_swing_s);
  const double unit = std::max(1.0, noise_px) *
                      std::max(1.0, std::hypot(camera.image_width_px, camera.image_height_px) / kReferenceDiagonalPx);
  if (q.points == 0) {
    q.failures.push_back("no observed point falls in the frames solved");
    return q;
  }
  const double seen = static_cast<double>(q.points) / static_cast<double>(std::max<size_t>(1, q.expected));
  if (seen < o.min_seen_fraction) {
    q.failures.push_back(
        "only " + FormatFixed(100.0 * seen, 0) + " % of the leg points are seen in the frames solved (" +
        std::to_string(q.points) + " of " + std::to_string(q.expected) + "; at least " +
        FormatFixed(100.0 * o.min_seen_fraction, 0) +
        " % needed): the legs are mostly out of the image or untracked, and the rest would be guessed");
  }
  if (q.knee_forward_fraction > o.max_knee_forward_fraction) {
    q.failures.push_back("knees bent forwards (more than 15 degrees) in " +
                         FormatFixed(100.0 * q.knee_forward_fraction, 0) + " % of the frames (at most " +
                         FormatFixed(100.0 * o.max_knee_forward_fraction, 0) +
                         " %): no walker's knee bends so; the fit took a leg's swing in depth the wrong way (seen from "
                         "the front or the back), or the tracks label the legs' knees and ankles crosswise");
  }
  if (q.thigh_correlation > o.max_thigh_correlation) {
    q.failures.push_back("the thighs do not swing in turn (their angles correlate " +
                         FormatFixed(q.thigh_correlation, 2) + " over the frames solved; a walk's at most " +
                         FormatFixed(o.max_thigh_correlation, 2) +
                         "): no walking here (standing still, balancing, one pose held) or legs the fit could not "
                         "follow");
  }
  const double fraction = static_cast<double>(q.outliers) / static_cast<double>(q.points);
  if (fraction > o.max_outlier_fraction) {
    q.tracks_misfit = true;
    q.failures.push_back("outlier fraction " + FormatFixed(fraction, 3) + " (" + std::to_string(q.outliers) + " of " +
                         std::to_string(q.points) + " points further than " + FormatFixed(q.outlier_px, 1) +
                         " px from the fit) is above " + FormatFixed(o.max_outlier_fraction, 2));
  }
  if (q.rms_all_px > o.max_rms_px * unit) {
    q.tracks_misfit = true;
    q.failures.push_back("RMS reprojection over all points " + FormatFixed(q.rms_all_px, 1) + " px is above " +
                         FormatFixed(o.max_rms_px * unit, 1) + " px");
  }
  for (int k = 0; k < 2; ++k) {
    if (ratio[k] > o.max_leg_ratio) {
      q.tracks_misfit = true;
      q.failures.push_back(std::string("left/right ") + (k == 0 ? "thigh" : "shank") + " length ratio " +
                           FormatFixed(ratio[k], 2) + " (apparent lengths in the image) is above " +
                           FormatFixed(o.max_leg_ratio, 2) + ": one person's legs are alike");
    }
  }
  return q;
}

std::vector<Stretch> SubjectStretches(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels,
                                      const std::vector<double>& times_s) {
  using Row = std::array<Eigen::Vector2d, kNumJoints>;
  std::vector<Stretch> out;
  const size_t n = pixels.size();
  if (n == 0) return out;
  size_t begin = 0;
  const Row* last = nullptr;
  double last_time = 0;
  for (size_t f = 0; f < n; ++f) {
    Eigen::Vector2d centre;
    double size = 0;
    if (!LegBox(pixels[f], &centre, &size)) continue;  // Too little of the legs seen: joins the stretch it is in.
    const double time = TimeAt(times_s, f);
    if (last != nullptr) {
      // The two frames' boxes over the points seen in both: legs leaving the
      // image change which points are seen, and the box of the rest moved
      // by a leg's length (a walk passing the frame's lower edge taken for
      // another person).
      Row a, b;
      for (int j = 0; j < kNumJoints; ++j) {
        const bool both = Seen(pixels[f][j]) && Seen((*last)[j]);
        a[j] = both ? pixels[f][j] : Eigen::Vector2d(kNaN, kNaN);
        b[j] = both ? (*last)[j] : Eigen::Vector2d(kNaN, kNaN);
      }
      Eigen::Vector2d ca, cb;
      double sa = 0, sb = 0;
      if (LegBox(a, &ca, &sa) && LegBox(b, &cb, &sb)) {
        const double scale = std::max(sa, sb);
        const double dt = std::max(0.0, time - last_time);
        const double allowed = 0.5 * scale + 3.0 * scale * dt;
        const bool jumped = (ca - cb).norm() > allowed;
        const bool resized = dt < 0.5 && std::max(sa, sb) > 2.5 * std::min(sa, sb);
        if (jumped || resized) {
          out.push_back({begin, f});
          begin = f;
        }
      }
    }
    last = &pixels[f];
    last_time = time;
  }
  out.push_back({begin, n});
  return out;
}

std::vector<Stretch> SeenStretches(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels,
                                   const std::vector<double>& times_s, double min_gap_s) {
  std::vector<Stretch> out;
  bool open = false;
  size_t begin = 0, last_seen = 0;
  for (size_t f = 0; f < pixels.size(); ++f) {
    if (std::all_of(pixels[f].begin(), pixels[f].end(), [](const Eigen::Vector2d& p) { return std::isnan(p.x()); })) {
      continue;
    }
    // From the last sighting to this one the subject was out of view.
    if (open && TimeAt(times_s, f) - TimeAt(times_s, last_seen) >= min_gap_s) {
      out.push_back({begin, last_seen + 1});
      open = false;
    }
    if (!open) begin = f;
    open = true;
    last_seen = f;
  }
  if (open) out.push_back({begin, last_seen + 1});
  return out;
}

Stretch MostlySeenPart(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels, Stretch stretch,
                       const std::array<bool, 2>& legs) {
  int tracked = 0;
  for (bool leg : legs) tracked += leg ? 3 : 0;
  const auto mostly_seen = [&](size_t f) {
    int seen = 0;
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (!legs[static_cast<int>(side)]) continue;
      const LegJoints lj = LegOf(side);
      for (Joint j : {lj.hip, lj.knee, lj.ankle}) seen += Seen(pixels[f][JointIndex(j)]) ? 1 : 0;
    }
    return 3 * seen >= 2 * tracked;
  };
  Stretch part = stretch;
  while (part.begin < part.end && !mostly_seen(part.begin)) ++part.begin;
  while (part.end > part.begin && !mostly_seen(part.end - 1)) --part.end;
  return part.begin < part.end ? part : stretch;
}

std::string UnseenLegJoints(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels, Stretch stretch,
                            const std::array<bool, 2>& legs) {
  std::string unseen;
  for (Side side : {Side::kLeft, Side::kRight}) {
    if (!legs[static_cast<int>(side)]) continue;
    const LegJoints lj = LegOf(side);
    for (Joint j : {lj.hip, lj.knee, lj.ankle}) {
      bool seen = false;
      for (size_t f = stretch.begin; f < stretch.end && !seen; ++f) seen = Seen(pixels[f][JointIndex(j)]);
      if (!seen) unseen += std::string(unseen.empty() ? "" : " ") + std::string(JointName(j));
    }
  }
  return unseen;
}

}  // namespace gaitlift::reconstruct
