// Synthetic 2D tracks from known 3D joints: the bench every reconstruction
// capability is measured on. Projection through a calibrated camera
// (distortion included), seeded Gaussian pixel noise, dropouts and gross
// mistracks; points outside the image or behind the camera are not observed.
#pragma once

#include <cstdint>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/types.h"

namespace gaitlift::synth {

struct SynthOptions {
  double noise_px = 0.0;          // Standard deviation of Gaussian pixel noise, per axis.
  std::uint64_t seed = 1;         // Same seed, same tracks.
  double dropout = 0.0;           // Probability that an observation is missing.
  double outlier_fraction = 0.0;  // Probability that an observation is a gross mistrack.
  double outlier_px = 30.0;       // A mistrack moves the point this far, in a random direction.
  bool keep_offscreen = false;    // Keep points that fall outside the image.
  Status Validate() const;
};

// How a level camera is placed beside the walk when the camera file has no pose.
struct CameraPlacement {
  double distance_m = 5.0;       // Horizontal distance from the middle of the walk.
  double yaw_deg = 90.0;         // Angle between the view direction and the walking direction (90 = side view).
  double camera_height_m = 1.0;  // Height of the optical centre above the floor.
  Status Validate() const;
};

// Walking direction: the mean hip's horizontal displacement over the clip,
// or the facing direction of the pelvis when the subject walks on the spot.
Eigen::Vector3d WalkingDirection(const JointTrajectories3d& truth);

// Returns `intrinsics` with a level pose (optical axis horizontal) placed per `placement`.
camera::CameraModel PlaceLevelCamera(const camera::CameraModel& intrinsics, const JointTrajectories3d& truth,
                                     const CameraPlacement& placement);

struct SynthReport {
  size_t observations = 0;  // Points written as observed.
  size_t offscreen = 0;     // Points outside the image or behind the camera.
  size_t dropped = 0;       // Points removed as dropouts.
  size_t outliers = 0;      // Points turned into gross mistracks.
};

// Projects every present joint of `truth`; frames and times carry over.
StatusOr<Tracks2d> SynthesiseTracks(const JointTrajectories3d& truth, const camera::CameraModel& camera,
                                    const SynthOptions& options, SynthReport* report);

}  // namespace gaitlift::synth
