#include "gaitlift/synth/synth.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "gaitlift/core/units.h"

namespace gaitlift::synth {
namespace {

constexpr double kGravity = 9.81;  // m/s^2

// Portable Gaussian and uniform draws (std::normal_distribution differs
// between standard libraries; these give the same tracks everywhere).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double Uniform() {  // In [0, 1).
    return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);
  }
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0.0;
    do {
      u1 = Uniform();
    } while (u1 <= 0.0);
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace

Status SynthOptions::Validate() const {
  if (!(noise_px >= 0) || !std::isfinite(noise_px)) return InvalidArgument("--noise-px: must be a finite number >= 0");
  if (!(dropout >= 0 && dropout < 1)) return InvalidArgument("--dropout: must be in [0, 1)");
  if (!(outlier_fraction >= 0 && outlier_fraction < 1)) return InvalidArgument("--outliers: must be in [0, 1)");
  if (!(outlier_px >= 0) || !std::isfinite(outlier_px)) return InvalidArgument("--outlier-px: must be >= 0");
  if (!(detector_bias >= 0 && detector_bias < 0.5)) return InvalidArgument("--detector-bias: must be in [0, 0.5)");
  if (!(detector_jitter_px >= 0) || !std::isfinite(detector_jitter_px)) {
    return InvalidArgument("--detector-jitter-px: must be a finite number >= 0");
  }
  if (!(swap_rate >= 0 && swap_rate <= 1)) return InvalidArgument("--swap-rate: must be in [0, 1]");
  return Status::Ok();
}

Status CameraPlacement::Validate() const {
  if (!(distance_m > 0) || !std::isfinite(distance_m)) return InvalidArgument("--distance: must be > 0 metres");
  if (!std::isfinite(yaw_deg)) return InvalidArgument("--yaw: must be a finite angle in degrees");
  if (!std::isfinite(camera_height_m)) return InvalidArgument("--cam-height: must be finite metres");
  if (!(std::abs(pitch_deg) < 80)) return InvalidArgument("--pitch: must be between -80 and 80 degrees");
  return Status::Ok();
}

Status PathOptions::Validate() const {
  if (kind != Kind::kAsRecorded && !(std::abs(radius_m) >= 0.3 && std::isfinite(radius_m))) {
    return InvalidArgument("--radius: must be at least 0.3 m (negative turns right)");
  }
  if (!(hip_width_m == 0 || (hip_width_m >= 0.03 && hip_width_m <= 0.5))) {
    return InvalidArgument("--hip-width: must be between 0.03 and 0.5 m (0 = as recorded)");
  }
  if (!(std::abs(leg_splay_deg) <= 45)) return InvalidArgument("--leg-splay: must be between -45 and 45 degrees");
  if (repeat_to_frames > 100'000'000) return InvalidArgument("--repeat-to: at most 100,000,000 frames");
  return Status::Ok();
}

Eigen::Vector3d WalkingDirection(const JointTrajectories3d& truth) {
  const size_t n = truth.num_frames();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (n >= 2) {
    d = truth.at(n - 1, Joint::kMidHip) - truth.at(0, Joint::kMidHip);
    d.y() = 0.0;
  }
  if (d.norm() < 0.3) {
    // On the spot: the pelvis faces left x up.
    Eigen::Vector3d facing = Eigen::Vector3d::Zero();
    for (size_t f = 0; f < n; ++f) {
      const Eigen::Vector3d left = truth.at(f, Joint::kLHip) - truth.at(f, Joint::kRHip);
      facing += left.cross(Eigen::Vector3d::UnitY());
    }
    facing.y() = 0.0;
    d = facing;
  }
  if (d.norm() < 1e-9) return Eigen::Vector3d::UnitZ();
  return d.normalized();
}

WalkGeometry MeasureWalk(const JointTrajectories3d& truth) {
  WalkGeometry g;
  g.direction = WalkingDirection(truth);
  for (size_t f = 0; f < truth.num_frames(); ++f) g.middle_m += truth.at(f, Joint::kMidHip);
  g.middle_m /= static_cast<double>(std::max<size_t>(1, truth.num_frames()));
  g.middle_m.y() = 0.0;
  return g;
}

namespace {

// Moves each leg along the hips' axis so that they are `width_m` apart.
JointTrajectories3d SetHipWidth(const JointTrajectories3d& truth, double width_m) {
  JointTrajectories3d out = truth;
  for (size_t f = 0; f < truth.num_frames(); ++f) {
    const Eigen::Vector3d axis = truth.at(f, Joint::kLHip) - truth.at(f, Joint::kRHip);
    const double now = axis.norm();
    if (!(now > 1e-6)) continue;
    const Eigen::Vector3d shift = 0.5 * (width_m - now) * axis / now;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      const double sign = side == Side::kLeft ? 1.0 : -1.0;
      for (Joint j : {lj.hip, lj.knee, lj.ankle, lj.heel, lj.toe}) {
        if (truth.has_joint[JointIndex(j)]) out.at(f, j) += sign * shift;
      }
    }
  }
  return out;
}

// Turns each leg outwards by `deg` about the vertical through its hip.
JointTrajectories3d SplayLegs(const JointTrajectories3d& truth, double deg) {
  JointTrajectories3d out = truth;
  for (size_t f = 0; f < truth.num_frames(); ++f) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      // Outwards is a turn to the left for the left leg (about +Y), to the right for the right one.
      const double angle = DegToRad((side == Side::kLeft ? 1.0 : -1.0) * deg);
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
      const Eigen::Vector3d hip = truth.at(f, lj.hip);
      for (Joint j : {lj.knee, lj.ankle, lj.heel, lj.toe}) {
        if (truth.has_joint[JointIndex(j)]) out.at(f, j) = hip + turn * (truth.at(f, j) - hip);
      }
    }
  }
  return out;
}

// The hip line's heading in frame f: the angle about the vertical of the
// right hip -> left hip direction, from +Z towards +X.
double HipYaw(const JointTrajectories3d& t, size_t f) {
  const Eigen::Vector3d left = t.at(f, Joint::kLHip) - t.at(f, Joint::kRHip);
  return std::atan2(left.x(), left.z());
}

// Root-relative leg joints of frame f (hips, knees, ankles), turned about
// the vertical so the hip line points along +Z: Repeat straightens a walk's
// turn, so two frames join as well as their poses match in the walker's
// own frame, whichever way each faced.
std::array<Eigen::Vector3d, 6> Pose(const JointTrajectories3d& t, size_t f) {
  const Eigen::Vector3d root = t.at(f, Joint::kMidHip);
  const Eigen::Matrix3d unturn = Eigen::AngleAxisd(-HipYaw(t, f), Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::array<Eigen::Vector3d, 6> p;
  int k = 0;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const LegJoints lj = LegOf(side);
    for (Joint j : {lj.hip, lj.knee, lj.ankle}) p[k++] = unturn * (t.at(f, j) - root);
  }
  return p;
}

JointTrajectories3d Repeat(const JointTrajectories3d& t, size_t frames) {
  const CycleStretch c = FindCycleStretch(t);
  const size_t length = c.end - c.first;
  JointTrajectories3d out;
  out.Resize(frames);
  out.has_joint = t.has_joint;
  const double dt = t.num_frames() > 1 && std::isfinite(t.times_s[1] - t.times_s[0]) ? t.times_s[1] - t.times_s[0] : 1.0 / 30.0;
  // A walk that curves turns between the stretch's ends (SFU's Walking001 by
  // 34 degrees in 8 s): each repeat would start with the pelvis turned back
  // by that much in one frame. The turn is taken out evenly over the stretch
  // instead (frame i of it turned about the vertical through the first
  // frame's root by i / length of it), so the repeats join with neither a
  // jump nor a turn: the curve is straightened.
  const double turn_rad = std::remainder(HipYaw(t, c.end) - HipYaw(t, c.first), 2 * M_PI);
  const Eigen::Vector3d pivot = t.at(c.first, Joint::kMidHip);
  auto straightening = [&](size_t src) {
    const double share = static_cast<double>(src - c.first) / static_cast<double>(length);
    return Eigen::AngleAxisd(-share * turn_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  };
  Eigen::Vector3d travel = straightening(c.end) * (t.at(c.end, Joint::kMidHip) - pivot);
  travel.y() = 0.0;
  for (size_t i = 0; i < frames; ++i) {
    const size_t k = i / length, src = c.first + i % length;
    out.frames[i] = static_cast<long long>(i);
    out.times_s[i] = static_cast<double>(i) * dt;
    const Eigen::Matrix3d turn = straightening(src);
    for (int j = 0; j < kNumJoints; ++j) {
      out.positions[i][j] = pivot + turn * (t.positions[src][j] - pivot) + static_cast<double>(k) * travel;
    }
  }
  return out;
}

JointTrajectories3d OnTreadmill(const JointTrajectories3d& t) {
  JointTrajectories3d out = t;
  const size_t n = t.num_frames();
  if (n < 2) return out;
  const Eigen::Vector3d d = WalkingDirection(t);
  const double along = (t.at(n - 1, Joint::kMidHip) - t.at(0, Joint::kMidHip)).dot(d);
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Vector3d shift = along * static_cast<double>(f) / static_cast<double>(n - 1) * d;
    for (auto& p : out.positions[f]) p -= shift;
  }
  return out;
}

}  // namespace

CycleStretch FindCycleStretch(const JointTrajectories3d& t) {
  CycleStretch best;
  const size_t n = t.num_frames();
  best.end = n > 0 ? n - 1 : 0;
  best.mismatch_m = INFINITY;
  if (n < 8) return best;
  // First frame in the first third, end in the last third: the longest
  // stretch is what matters, so the ends are searched where it is long.
  for (size_t a = 0; a < n / 3; ++a) {
    const auto pa = Pose(t, a);
    for (size_t b = n - 1; b > n - 1 - n / 3 && b > a + 2; --b) {
      const auto pb = Pose(t, b);
      double sum = 0;
      for (size_t k = 0; k < pa.size(); ++k) sum += (pa[k] - pb[k]).squaredNorm();
      const double rms = std::sqrt(sum / static_cast<double>(pa.size()));
      if (rms < best.mismatch_m) best = {a, b, rms};
    }
  }
  return best;
}

JointTrajectories3d LayOnPath(const JointTrajectories3d& recorded, const PathOptions& path, WalkGeometry* geometry) {
  JointTrajectories3d truth = path.repeat_to_frames > 0 ? Repeat(recorded, path.repeat_to_frames) : recorded;
  if (path.treadmill) truth = OnTreadmill(truth);
  if (path.hip_width_m > 0) truth = SetHipWidth(truth, path.hip_width_m);
  if (path.leg_splay_deg != 0) truth = SplayLegs(truth, path.leg_splay_deg);
  if (path.kind == PathOptions::Kind::kAsRecorded || truth.num_frames() == 0) {
    if (geometry) *geometry = MeasureWalk(truth);
    return truth;
  }
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d d = WalkingDirection(truth);
  const Eigen::Vector3d l = up.cross(d);  // The walker's left.
  Eigen::Vector3d start = truth.at(0, Joint::kMidHip);
  start.y() = 0.0;
  const double r = path.radius_m;
  const Eigen::Vector3d centre = start + r * l;
  JointTrajectories3d out = truth;
  // Progress along the recorded direction, and its rate over about half a second.
  const size_t n = truth.num_frames();
  std::vector<double> progress(n);
  for (size_t f = 0; f < n; ++f) progress[f] = (truth.at(f, Joint::kMidHip) - start).dot(d);
  auto speed = [&](size_t f) {
    const double dt = n > 1 && std::isfinite(truth.times_s[1] - truth.times_s[0]) ? truth.times_s[1] - truth.times_s[0] : 1.0 / 30.0;
    const size_t half = std::max<size_t>(1, static_cast<size_t>(0.25 / dt));
    const size_t a = f > half ? f - half : 0, b = std::min(n - 1, f + half);
    return b > a ? (progress[b] - progress[a]) / (static_cast<double>(b - a) * dt) : 0.0;
  };
  for (size_t f = 0; f < truth.num_frames(); ++f) {
    // The frame's progress along the recorded direction sets its arc angle;
    // its joints keep their offsets from the point reached, turned with the
    // path's tangent.
    const double s = (truth.at(f, Joint::kMidHip) - start).dot(d);
    const double theta = s / r;
    const Eigen::Vector3d on_path = centre + r * (std::sin(theta) * d - std::cos(theta) * l);
    const Eigen::Vector3d tangent = std::cos(theta) * d + std::sin(theta) * l;
    const Eigen::Vector3d normal = up.cross(tangent);
    const Eigen::Vector3d reached = start + s * d;
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector3d& p = truth.positions[f][j];
      if (p.array().isNaN().any()) continue;
      const Eigen::Vector3d q = p - reached;
      if (path.kind == PathOptions::Kind::kCircle) {
        out.positions[f][j] = on_path + q.dot(d) * tangent + q.dot(l) * normal + p.y() * up;
        continue;
      }
      // Planted: the joint's own progress sets its angle.
      const double sj = (p - start).dot(d), tj = sj / r;
      const Eigen::Vector3d tangent_j = std::cos(tj) * d + std::sin(tj) * l;
      const Eigen::Vector3d at_j = centre + r * (std::sin(tj) * d - std::cos(tj) * l);
      out.positions[f][j] = at_j + (p - start).dot(l) * up.cross(tangent_j) + p.y() * up;
    }
    if (path.lean) {
      // Leaning left (a left turn, r > 0) turns the frame about its tangent
      // by minus the lean angle.
      const double v = speed(f);
      const double lean = std::atan(v * v / (kGravity * r));
      Eigen::Vector3d pivot = out.at(f, Joint::kMidHip);
      pivot.y() = 0.0;
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(-lean, tangent).toRotationMatrix();
      for (int j = 0; j < kNumJoints; ++j) {
        if (!out.positions[f][j].array().isNaN().any()) out.positions[f][j] = pivot + turn * (out.positions[f][j] - pivot);
      }
    }
    if (path.kind == PathOptions::Kind::kCirclePlanted) {
      // The limbs their recorded lengths again, from the hip down.
      for (Side side : {Side::kLeft, Side::kRight}) {
        const LegJoints lj = LegOf(side);
        const std::pair<Joint, Joint> links[] = {{lj.hip, lj.knee}, {lj.knee, lj.ankle}, {lj.ankle, lj.toe}, {lj.ankle, lj.heel}};
        for (const auto& [a, b] : links) {
          if (!truth.has_joint[JointIndex(a)] || !truth.has_joint[JointIndex(b)]) continue;
          const Eigen::Vector3d v = out.at(f, b) - out.at(f, a);
          if (!(v.norm() > 1e-9)) continue;
          out.at(f, b) = out.at(f, a) + v.normalized() * (truth.at(f, b) - truth.at(f, a)).norm();
        }
      }
    }
  }
  if (geometry) {
    geometry->middle_m = centre;
    geometry->direction = d;
  }
  return out;
}

camera::CameraModel PlaceCamera(const camera::CameraModel& intrinsics, const WalkGeometry& walk,
                                const CameraPlacement& placement) {
  const Eigen::Vector3d view =
      Eigen::AngleAxisd(DegToRad(placement.yaw_deg), Eigen::Vector3d::UnitY()) * walk.direction;
  Eigen::Vector3d eye = walk.middle_m - placement.distance_m * view;
  eye.y() = placement.camera_height_m;
  // Level axes, then the pitch about the camera's x axis (down for positive).
  const Eigen::Vector3d level_z = view.normalized();
  const Eigen::Vector3d level_y = -Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x_cam = level_y.cross(level_z);
  const double pitch = DegToRad(placement.pitch_deg);
  const Eigen::Vector3d z_cam = std::cos(pitch) * level_z - std::sin(pitch) * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d y_cam = z_cam.cross(x_cam);
  camera::CameraModel cam = intrinsics;
  cam.cam_from_world_rotation.row(0) = x_cam.transpose();
  cam.cam_from_world_rotation.row(1) = y_cam.transpose();
  cam.cam_from_world_rotation.row(2) = z_cam.transpose();
  cam.cam_from_world_translation_m = -cam.cam_from_world_rotation * eye;
  cam.has_extrinsics = true;
  return cam;
}

namespace {

// A real detector's systematic error, drawn once per clip from its own
// random stream (so that the white-noise tracks of a seed stay the same).
class DetectorModel {
 public:
  DetectorModel(const JointTrajectories3d& truth, const camera::CameraModel& camera, const SynthOptions& o)
      : truth_(truth), camera_(camera), o_(o), rng_(o.seed ^ 0x9e3779b97f4a7c15ull) {
    // Leg length (median hip-ankle chain) sets the bias's size in metres.
    std::vector<double> legs;
    for (size_t f = 0; f < truth.num_frames(); ++f) {
      for (Side side : {Side::kLeft, Side::kRight}) {
        const LegJoints lj = LegOf(side);
        const double a = (truth.at(f, lj.hip) - truth.at(f, lj.knee)).norm();
        const double b = (truth.at(f, lj.knee) - truth.at(f, lj.ankle)).norm();
        if (std::isfinite(a + b)) legs.push_back(a + b);
      }
    }
    double leg = 0.85;
    if (!legs.empty()) {
      std::nth_element(legs.begin(), legs.begin() + static_cast<long>(legs.size() / 2), legs.end());
      leg = legs[legs.size() / 2];
    }
    // One offset per kind of joint in the body's frame (forward, up,
    // outwards), mirrored between the sides: detectors misplace a hip or a
    // knee the same way on both legs.
    for (auto& b : bias_) {
      for (int k = 0; k < 3; ++k) b[k] = o.detector_bias * leg * rng_.Gaussian();
    }
    jitter_.assign(kNumJoints, Eigen::Vector2d::Zero());
  }

  bool Active() const { return o_.detector_bias > 0 || o_.detector_jitter_px > 0 || o_.swap_rate > 0; }

  // The point a detector reports for joint j of frame f (before white noise).
  Eigen::Vector3d Biased(size_t f, int j) const {
    const Eigen::Vector3d& p = truth_.positions[f][j];
    if (o_.detector_bias <= 0) return p;
    Eigen::Vector3d left = truth_.at(f, Joint::kLHip) - truth_.at(f, Joint::kRHip);
    left.y() = 0.0;
    if (!(left.norm() > 1e-6)) return p;
    left.normalize();
    const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d fwd = left.cross(up);
    const Joint joint = static_cast<Joint>(j);
    const int kind = KindOf(joint);
    if (kind < 0) return p;
    const double outwards = IsLeft(joint) ? 1.0 : -1.0;
    const std::array<double, 3>& b = bias_[kind];
    return p + b[0] * fwd + b[1] * up + b[2] * outwards * left;
  }

  // Advances the correlated jitter to frame f (dt seconds after the last).
  void Step(double dt) {
    if (o_.detector_jitter_px <= 0) return;
    const double a = std::exp(-dt / 0.1), k = std::sqrt(1.0 - a * a) * o_.detector_jitter_px;
    for (Eigen::Vector2d& v : jitter_) {
      const double gx = rng_.Gaussian(), gy = rng_.Gaussian();
      v = a * v + k * Eigen::Vector2d(gx, gy);
    }
  }
  Eigen::Vector2d Jitter(int j) const { return jitter_[static_cast<size_t>(j)]; }

  // Whether the lower legs' labels are swapped in frame f: each crossing of
  // the ankles in the image toggles a swap with probability swap_rate.
  bool Swapped(size_t f) {
    if (o_.swap_rate <= 0) return false;
    const auto l = camera_.ImgFromWorld(truth_.at(f, Joint::kLAnkle));
    const auto r = camera_.ImgFromWorld(truth_.at(f, Joint::kRAnkle));
    const double u = rng_.Uniform();
    if (!l || !r) return swapped_;
    const int order = l->x() < r->x() ? -1 : 1;
    if (order_ != 0 && order != order_ && u < o_.swap_rate) swapped_ = !swapped_;
    order_ = order;
    return swapped_;
  }

 private:
  static int KindOf(Joint j) {
    switch (j) {
      case Joint::kLHip: case Joint::kRHip: return 0;
      case Joint::kLKnee: case Joint::kRKnee: return 1;
      case Joint::kLAnkle: case Joint::kRAnkle: return 2;
      case Joint::kLToe: case Joint::kRToe: return 3;
      case Joint::kLHeel: case Joint::kRHeel: return 4;
      default: return -1;
    }
  }
  static bool IsLeft(Joint j) {
    return j == Joint::kLHip || j == Joint::kLKnee || j == Joint::kLAnkle || j == Joint::kLToe || j == Joint::kLHeel;
  }

  const JointTrajectories3d& truth_;
  const camera::CameraModel& camera_;
  const SynthOptions& o_;
  Rng rng_;
  std::array<std::array<double, 3>, 5> bias_{};
  std::vector<Eigen::Vector2d> jitter_;
  int order_ = 0;
  bool swapped_ = false;
};

// The joint whose label a lower-leg swap puts on joint j's column.
int SwappedJoint(int j) {
  const Joint joint = static_cast<Joint>(j);
  for (auto [a, b] : {std::pair{Joint::kLKnee, Joint::kRKnee}, std::pair{Joint::kLAnkle, Joint::kRAnkle},
                      std::pair{Joint::kLToe, Joint::kRToe}, std::pair{Joint::kLHeel, Joint::kRHeel}}) {
    if (joint == a) return JointIndex(b);
    if (joint == b) return JointIndex(a);
  }
  return j;
}

}  // namespace

StatusOr<Tracks2d> SynthesiseTracks(const JointTrajectories3d& truth, const camera::CameraModel& camera,
                                    const SynthOptions& options, SynthReport* report) {
  GAITLIFT_RETURN_IF_ERROR(options.Validate());
  GAITLIFT_RETURN_IF_ERROR(camera.Validate());
  GAITLIFT_RETURN_IF_ERROR(truth.Validate());
  *report = SynthReport();
  Tracks2d tracks;
  tracks.Resize(truth.num_frames());
  tracks.has_joint = truth.has_joint;
  // MidHip is derived from the hips; trackers that give it are read as such,
  // but synth writes only the joints a marker set would carry.
  tracks.has_joint[JointIndex(Joint::kMidHip)] = false;
  Rng rng(options.seed);
  DetectorModel detector(truth, camera, options);
  for (size_t f = 0; f < truth.num_frames(); ++f) {
    tracks.frames[f] = truth.frames[f];
    tracks.times_s[f] = truth.times_s[f];
    if (detector.Active()) {
      const double dt = f > 0 && std::isfinite(truth.times_s[f] - truth.times_s[f - 1])
                            ? truth.times_s[f] - truth.times_s[f - 1]
                            : 1.0 / 30.0;
      detector.Step(dt);
    }
    const bool swapped = detector.Swapped(f);
    if (swapped) ++report->swapped_frames;
    for (int j = 0; j < kNumJoints; ++j) {
      if (!tracks.has_joint[j]) continue;
      // Draw every random number for every point, so that one option does
      // not shift the noise of the others.
      const double nx = rng.Gaussian(), ny = rng.Gaussian();
      const double u_drop = rng.Uniform(), u_out = rng.Uniform();
      const double ox = rng.Uniform();
      const int source = swapped ? SwappedJoint(j) : j;
      const Eigen::Vector3d& p = truth.positions[f][source];
      if (p.array().isNaN().any()) continue;
      const std::optional<Eigen::Vector2d> px = camera.ImgFromWorld(detector.Biased(f, source));
      if (!px || (!options.keep_offscreen && !camera.InImage(*px))) {
        ++report->offscreen;
        continue;
      }
      if (u_drop < options.dropout) {
        ++report->dropped;
        continue;
      }
      Eigen::Vector2d q = *px + options.noise_px * Eigen::Vector2d(nx, ny) + detector.Jitter(source);
      if (u_out < options.outlier_fraction) {
        const double angle = 2.0 * M_PI * ox;
        q += options.outlier_px * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        ++report->outliers;
      }
      Observation2d& o = tracks.points[f][j];
      o.x_px = q.x();
      o.y_px = q.y();
      o.confidence = 1.0;
      ++report->observations;
    }
  }
  GAITLIFT_RETURN_IF_ERROR(tracks.Validate());
  return tracks;
}

}  // namespace gaitlift::synth
