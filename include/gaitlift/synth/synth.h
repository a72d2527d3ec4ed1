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
  // A real 2D detector's error on top of the white noise (0 = off): each
  // joint's centre biased by a fixed offset (this fraction of the subject's
  // leg length in the image, in a direction of its own), jitter correlated
  // over ~0.1 s with the same standard deviation as noise_px, and the legs'
  // labels swapped for stretches where the legs cross in the image (a swap
  // lasting ~0.5-2 s from each crossing with probability swap_rate).
  double detector_bias = 0.0;       // Fraction of the apparent leg length (0.03: 3 %).
  double detector_jitter_px = 0.0;  // Standard deviation of the correlated jitter.
  double swap_rate = 0.0;           // Probability that a leg crossing starts a swap.
  Status Validate() const;
};

// The path the mocap walk is laid on before the camera sees it.
struct PathOptions {
  enum class Kind { kAsRecorded, kCircle, kCirclePlanted };
  Kind kind = Kind::kAsRecorded;
  // Circle: each frame turned rigidly about the vertical by its arc angle
  // (distance walked / radius), so the recorded gait follows a circle of this
  // radius; positive turns left, negative right. Planted: each joint turned
  // by its own arc angle (the space bent onto the circle), then the limbs
  // made their lengths again from the hip down: a planted foot stays
  // planted, and the legs turn against the pelvis through a stance as they
  // do walking round a bend.
  double radius_m = 1.5;
  // On a circle the walker leans into the bend, by atan(v^2 / (g r)) at its
  // speed v (the centripetal acceleration over gravity), about the path's
  // tangent through the ground under the hips.
  bool lean = true;
  // Other skeletons put "the hip" elsewhere: when > 0, each leg is moved
  // rigidly along the pelvis's left-right axis so that the hip joints are
  // this far apart in every frame (limb lengths unchanged).
  double hip_width_m = 0.0;
  // Each leg turned outwards about the vertical through its hip by this
  // angle (degrees; negative inwards), as a hip's external rotation or
  // another skeleton's joint axes put it: the leg planes then splay from the
  // pelvis's heading.
  double leg_splay_deg = 0.0;
  // When > 0: whole gait cycles of the clip (the stretch whose last pose
  // best matches its first) repeated until the walk is this many frames
  // long, each repeat carried on from where the last one ended.
  size_t repeat_to_frames = 0;
  // Walking in place: the mean travel along the walking direction taken
  // out (applied after the repeats, before the path).
  bool treadmill = false;
  Status Validate() const;
};

// The stretch of whole gait cycles that PathOptions::repeat_to_frames loops: frames
// [first, end) whose pose at `end` best matches the one at `first`, each
// pose in the walker's own frame (the hip line's heading taken out: the
// repeats straighten a turn).
struct CycleStretch {
  size_t first = 0, end = 0;
  double mismatch_m = 0.0;  // RMS over the leg joints, root-relative, heading taken out.
};
CycleStretch FindCycleStretch(const JointTrajectories3d& truth);

// Where a walk is, for placing a camera beside it (world, horizontal).
struct WalkGeometry {
  Eigen::Vector3d middle_m = Eigen::Vector3d::Zero();     // On the floor (y = 0).
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // Unit, horizontal.
};

// The middle of the mid-hip's path and the walking direction.
WalkGeometry MeasureWalk(const JointTrajectories3d& truth);

// Lays the walk on the path (frames, times and limb lengths unchanged);
// `geometry` (optional) gets the circle's centre and the first frame's
// walking direction.
JointTrajectories3d LayOnPath(const JointTrajectories3d& truth, const PathOptions& path,
                              WalkGeometry* geometry = nullptr);

// How a camera is placed beside the walk when the camera file has no pose.
struct CameraPlacement {
  double distance_m = 5.0;       // Horizontal distance from the middle of the walk.
  double yaw_deg = 90.0;         // Angle between the view direction and the walking direction (90 = side view).
  double camera_height_m = 1.0;  // Height of the optical centre above the floor.
  double pitch_deg = 0.0;        // Optical axis tilted down by this much (negative: up); 0 = level.
  Status Validate() const;
};

// Walking direction: the mean hip's horizontal displacement over the clip,
// or the facing direction of the pelvis when the subject walks on the spot.
Eigen::Vector3d WalkingDirection(const JointTrajectories3d& truth);

// Returns `intrinsics` with a pose placed per `placement`: the optical axis
// turned by yaw from the walking direction and pitched down by pitch_deg.
// For a walk laid on a circle, the middle is the circle's centre and the
// walking direction the direction at the first frame.
camera::CameraModel PlaceCamera(const camera::CameraModel& intrinsics, const WalkGeometry& walk,
                                const CameraPlacement& placement);
inline camera::CameraModel PlaceCamera(const camera::CameraModel& intrinsics, const JointTrajectories3d& truth,
                                       const CameraPlacement& placement) {
  return PlaceCamera(intrinsics, MeasureWalk(truth), placement);
}

struct SynthReport {
  size_t observations = 0;  // Points written as observed.
  size_t offscreen = 0;     // Points outside the image or behind the camera.
  size_t dropped = 0;       // Points removed as dropouts.
  size_t outliers = 0;      // Points turned into gross mistracks.
  size_t swapped_frames = 0;  // Frames whose lower legs' labels are swapped (detector model).
};

// Projects every present joint of `truth`; frames and times carry over.
StatusOr<Tracks2d> SynthesiseTracks(const JointTrajectories3d& truth, const camera::CameraModel& camera,
                                    const SynthOptions& options, SynthReport* report);

}  // namespace gaitlift::synth
