#include "gaitlift/synth/synth.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace gaitlift::synth {
namespace {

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
  return Status::Ok();
}

Status CameraPlacement::Validate() const {
  if (!(distance_m > 0) || !std::isfinite(distance_m)) return InvalidArgument("--distance: must be > 0 metres");
  if (!std::isfinite(yaw_deg)) return InvalidArgument("--yaw: must be a finite angle in degrees");
  if (!std::isfinite(camera_height_m)) return InvalidArgument("--camera-height: must be finite metres");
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

camera::CameraModel PlaceLevelCamera(const camera::CameraModel& intrinsics, const JointTrajectories3d& truth,
                                     const CameraPlacement& placement) {
  const Eigen::Vector3d walk = WalkingDirection(truth);
  // Middle of the walk: the mean of the mid-hip's horizontal path.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (size_t f = 0; f < truth.num_frames(); ++f) centre += truth.at(f, Joint::kMidHip);
  centre /= std::max<size_t>(1, truth.num_frames());
  centre.y() = 0.0;
  const Eigen::Vector3d view =
      Eigen::AngleAxisd(placement.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()) * walk;
  Eigen::Vector3d eye = centre - placement.distance_m * view;
  eye.y() = placement.camera_height_m;
  const Eigen::Vector3d z_cam = view.normalized();
  const Eigen::Vector3d y_cam = -Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x_cam = y_cam.cross(z_cam);
  camera::CameraModel cam = intrinsics;
  cam.cam_from_world_rotation.row(0) = x_cam.transpose();
  cam.cam_from_world_rotation.row(1) = y_cam.transpose();
  cam.cam_from_world_rotation.row(2) = z_cam.transpose();
  cam.cam_from_world_translation_m = -cam.cam_from_world_rotation * eye;
  cam.has_extrinsics = true;
  return cam;
}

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
  for (size_t f = 0; f < truth.num_frames(); ++f) {
    tracks.frames[f] = truth.frames[f];
    tracks.times_s[f] = truth.times_s[f];
    for (int j = 0; j < kNumJoints; ++j) {
      if (!tracks.has_joint[j]) continue;
      // Draw every random number for every point, so that one option does
      // not shift the noise of the others.
      const double nx = rng.Gaussian(), ny = rng.Gaussian();
      const double u_drop = rng.Uniform(), u_out = rng.Uniform();
      const double ox = rng.Uniform();
      const Eigen::Vector3d& p = truth.positions[f][j];
      if (p.array().isNaN().any()) continue;
      const std::optional<Eigen::Vector2d> px = camera.ImgFromWorld(p);
      if (!px || (!options.keep_offscreen && !camera.InImage(*px))) {
        ++report->offscreen;
        continue;
      }
      if (u_drop < options.dropout) {
        ++report->dropped;
        continue;
      }
      Eigen::Vector2d q = *px + options.noise_px * Eigen::Vector2d(nx, ny);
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
