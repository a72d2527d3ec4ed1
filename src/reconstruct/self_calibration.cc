#include "gaitlift/reconstruct/self_calibration.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "gaitlift/core/text.h"
#include "gaitlift/core/units.h"
#include "robust_solver.h"

namespace gaitlift::reconstruct {
namespace {

// The search: this many rounds over the parameters, each step half the last.
constexpr int kRounds = 3;
// A focal length the cost holds no better than this (relative, 1 sigma) is
// not determined by the walk.
constexpr double kFocalDeterminedSigma = 0.2;
// The walker's distance must change by this factor for the focal length to show.
constexpr double kFocalDepthRatio = 1.4;
// Frames a second the search solves at (the final solve uses them all).
constexpr double kSearchFps = 15.0;

double FocalFromFov(int width_px, double fov_deg) { return 0.5 * width_px / std::tan(DegToRad(0.5 * fov_deg)); }

}  // namespace

std::string PinholeOverFloor::name(int k) const {
  static const char* kNames[] = {"focal length", "camera height", "pitch", "roll"};
  return kNames[k];
}
double PinholeOverFloor::step(int k) const {
  static const double kSteps[] = {0.15, 0.15, 3.0, 2.0};
  return kSteps[k];
}
double PinholeOverFloor::lower(int k) const {
  const double kLower[] = {std::log(0.25 * width_), 0.2, -35.0, -20.0};
  return kLower[k];
}
double PinholeOverFloor::upper(int k) const {
  const double kUpper[] = {std::log(6.0 * width_), 6.0, 60.0, 20.0};
  return kUpper[k];
}

camera::CameraModel PinholeOverFloor::Make(const std::vector<double>& p) const {
  camera::CameraModel cam;
  cam.image_width_px = width_;
  cam.image_height_px = height_;
  cam.fx_px = cam.fy_px = std::exp(p[kLogFocal]);
  cam.cx_px = 0.5 * (width_ - 1);
  cam.cy_px = 0.5 * (height_ - 1);
  // Looking along +Z, tilted down by the pitch, then rolled about the optical axis.
  const double pitch = DegToRad(p[kPitch]), roll = DegToRad(p[kRoll]);
  const Eigen::Vector3d z(0, -std::sin(pitch), std::cos(pitch));
  const Eigen::Vector3d y(0, -std::cos(pitch), -std::sin(pitch));
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d level;
  level.row(0) = x.transpose();
  level.row(1) = y.transpose();
  level.row(2) = z.transpose();
  cam.cam_from_world_rotation = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix() * level;
  cam.cam_from_world_translation_m = -cam.cam_from_world_rotation * Eigen::Vector3d(0, p[kHeight], 0);
  cam.has_extrinsics = true;
  return cam;
}

Status SelfCalibrationOptions::Validate() const {
  if (image_width_px <= 0 || image_height_px <= 0) {
    return InvalidArgument("--camera auto: the image size is needed (--image-size WxH, or --video)");
  }
  if (fov_deg && !(*fov_deg > 5 && *fov_deg < 170)) return InvalidArgument("--fov: degrees between 5 and 170");
  if (!(search_seconds > 1)) return InvalidArgument("self-calibration: search_seconds must be > 1");
  return Status::Ok();
}

std::string CameraEstimate::Summary() const {
  const double fov = RadToDeg(2.0 * std::atan(0.5 * camera.image_width_px / focal_px));
  return "camera estimated from the walk: focal length " + FormatFixed(focal_px, 0) + " px" +
         (focal_determined ? " +- " + FormatFixed(focal_sigma_px, 0) : " (given or assumed, not from the walk)") +
         " (" + FormatFixed(fov, 1) + " deg wide), " + FormatFixed(height_m, 2) + " +- " + FormatFixed(height_sigma_m, 2) +
         " m above the floor, pitched " + FormatFixed(pitch_deg, 1) + " +- " + FormatFixed(pitch_sigma_deg, 1) +
         " deg down, rolled " + FormatFixed(roll_deg, 1) + " +- " + FormatFixed(roll_sigma_deg, 1) + " deg; " +
         std::to_string(solves) + " solves";
}

StatusOr<CameraEstimate> EstimateCamera(const Tracks2d& tracks, const LegReconstructorOptions& solve,
                                        const SelfCalibrationOptions& o, const ProgressCallback& progress) {
  GAITLIFT_RETURN_IF_ERROR(o.Validate());
  GAITLIFT_RETURN_IF_ERROR(tracks.Validate());
  if (solve.solver != SolverKind::kRobust) return InvalidArgument("--camera auto: needs the robust solver");
  // The search solves a stretch of the walk, thinned to about 15 fps.
  camera::CameraModel probe;
  probe.image_width_px = o.image_width_px;
  probe.image_height_px = o.image_height_px;
  probe.fx_px = probe.fy_px = FocalFromFov(o.image_width_px, o.fov_deg.value_or(o.default_fov_deg));
  probe.cx_px = 0.5 * (o.image_width_px - 1);
  probe.cy_px = 0.5 * (o.image_height_px - 1);
  GAITLIFT_ASSIGN_OR_RETURN(SolverInput whole, PrepareInput(tracks, probe, solve));
  const int stride = std::max(1, static_cast<int>(std::floor(whole.fps / kSearchFps + 0.25)));
  const size_t keep = std::min(tracks.num_frames(), static_cast<size_t>(o.search_seconds * whole.fps));
  Tracks2d search;
  search.has_joint = tracks.has_joint;
  for (size_t f = 0; f < keep; f += static_cast<size_t>(stride)) {
    search.frames.push_back(static_cast<long long>(search.frames.size()));  // Renumbered: the times keep the rate.
    search.times_s.push_back(tracks.times_s[f]);
    search.points.push_back(tracks.points[f]);
  }
  LegReconstructorOptions quiet = solve;
  quiet.num_threads = 1;
  CameraEstimate e;
  auto cost = [&](const camera::CameraModel& cam) {
    ReconstructionReport r;
    ++e.solves;
    auto j = ReconstructLegs(search, cam, quiet, &r);
    return j.ok() ? r.final_cost : INFINITY;
  };
  // Start: a level camera of the assumed field of view; the floor under its
  // feet gives the height.
  ReconstructionReport level;
  ++e.solves;
  auto first = ReconstructLegs(search, probe, quiet, &level);
  if (!first.ok()) return first.status();
  const PinholeOverFloor family(o.image_width_px, o.image_height_px);
  std::vector<double> p(family.size());
  p[PinholeOverFloor::kLogFocal] = std::log(probe.fx_px);
  p[PinholeOverFloor::kHeight] = std::isfinite(level.camera_height_m) ? std::clamp(level.camera_height_m, 0.3, 5.0) : 1.5;
  p[PinholeOverFloor::kPitch] = 0.0;
  p[PinholeOverFloor::kRoll] = 0.0;
  double best = cost(family.Make(p));
  std::vector<double> curvature(family.size(), 0.0);
  // The focal length shows only in how the walker's image changes with
  // depth: held (at the hint, else the assumed field of view) unless the
  // walk's distance from the camera changes by kFocalDepthRatio or more.
  std::vector<double> distance;
  for (size_t f = 0; f < first->num_frames(); ++f) {
    const Eigen::Vector3d& m = first->at(f, Joint::kMidHip);
    if (!m.array().isNaN().any()) distance.push_back((m - Eigen::Vector3d(0, p[PinholeOverFloor::kHeight], 0)).norm());
  }
  std::sort(distance.begin(), distance.end());
  const double depth_ratio = distance.size() >= 10 ? distance[distance.size() * 9 / 10] / distance[distance.size() / 10] : 1.0;
  const bool hold_focal = o.fov_deg.has_value() || depth_ratio < kFocalDepthRatio;
  const int total = kRounds * family.size();
  int done = 0;
  for (int round = 0; round < kRounds; ++round) {
    const double shrink = std::pow(0.5, round);
    for (int k = 0; k < family.size(); ++k) {
      if (progress) progress(++done, static_cast<size_t>(total));
      if (k == PinholeOverFloor::kLogFocal && hold_focal) continue;
      const double h = family.step(k) * shrink;
      std::vector<double> a = p, b = p;
      a[k] = std::max(family.lower(k), p[k] - h);
      b[k] = std::min(family.upper(k), p[k] + h);
      const double ca = cost(family.Make(a)), cb = cost(family.Make(b));
      // A parabola through the three costs; its vertex, within two steps.
      const double c2 = (ca + cb - 2.0 * best) / (h * h);
      double next = p[k];
      if (c2 > 0 && std::isfinite(ca) && std::isfinite(cb)) {
        next = p[k] - 0.5 * (cb - ca) / h / c2;
        curvature[k] = c2;
      } else {
        next = ca < cb ? a[k] - h : b[k] + h;  // Downhill.
      }
      next = std::clamp(next, std::max(family.lower(k), p[k] - 2 * h), std::min(family.upper(k), p[k] + 2 * h));
      std::vector<double> q = p;
      q[k] = next;
      const double cq = cost(family.Make(q));
      // Keep the lowest of the four.
      const double lowest = std::min({best, ca, cb, cq});
      if (lowest == cq) p = q;
      else if (lowest == ca) p = a;
      else if (lowest == cb) p = b;
      best = lowest;
    }
  }
  // The cost is 1/2 sum of squared residuals in noise units: its second
  // derivative along a parameter is that parameter's information.
  auto sigma = [&](int k) { return curvature[k] > 0 ? 1.0 / std::sqrt(curvature[k]) : INFINITY; };
  e.camera = family.Make(p);
  e.focal_px = std::exp(p[PinholeOverFloor::kLogFocal]);
  e.height_m = p[PinholeOverFloor::kHeight];
  e.pitch_deg = p[PinholeOverFloor::kPitch];
  e.roll_deg = p[PinholeOverFloor::kRoll];
  e.focal_sigma_px = e.focal_px * sigma(PinholeOverFloor::kLogFocal);
  e.height_sigma_m = sigma(PinholeOverFloor::kHeight);
  e.pitch_sigma_deg = sigma(PinholeOverFloor::kPitch);
  e.roll_sigma_deg = sigma(PinholeOverFloor::kRoll);
  const bool undetermined = !hold_focal && !(sigma(PinholeOverFloor::kLogFocal) < kFocalDeterminedSigma);
  if (hold_focal || undetermined) {
    e.focal_determined = false;
    e.focal_sigma_px = 0;
    if (undetermined) {
      std::vector<double> q = p;
      q[PinholeOverFloor::kLogFocal] = std::log(probe.fx_px);
      e.camera = family.Make(q);
      e.focal_px = probe.fx_px;
    }
    if (!o.fov_deg) {
      e.notes.push_back("the walk does not determine the focal length (its distance from the camera changes by " +
                        FormatFixed(100.0 * (depth_ratio - 1.0), 0) +
                        " %: the focal length trades against distance); a field of view of " +
                        FormatFixed(o.default_fov_deg, 0) + " deg is assumed (phones' and action cameras' main lenses "
                        "see 60-80): give --fov DEG, or a calibration, for depth and distances you can trust");
    }
  }
  return e;
}

}  // namespace gaitlift::reconstruct
