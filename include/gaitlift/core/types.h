// Plain value types that travel between modules: 2D tracks in, 3D joint
// trajectories out. Each has Validate(); its comment lists the rules.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gaitlift/core/joints.h"
#include "gaitlift/core/status.h"

namespace gaitlift {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One 2D observation of a joint in one frame, in pixels (OpenCV image
// convention: x right, y down, (0,0) the centre of the top-left pixel).
struct Observation2d {
  double x_px = kNaN;
  double y_px = kNaN;
  double confidence = 0.0;  // 0..1; 0 means "not observed".
  bool valid() const { return confidence > 0.0 && std::isfinite(x_px) && std::isfinite(y_px); }
};

// 2D tracks of the joints over a sequence of frames.
// Rules (Validate): frame numbers strictly increasing; times, where given,
// finite and strictly increasing; every valid observation finite with
// confidence in (0, 1]; per-frame arrays as long as `frames`.
struct Tracks2d {
  std::vector<long long> frames;                              // Frame numbers.
  std::vector<double> times_s;                                // Seconds; NaN when the file had none.
  std::vector<std::array<Observation2d, kNumJoints>> points;  // [frame][joint].
  std::array<bool, kNumJoints> has_joint{};                   // Column present in the input.

  size_t num_frames() const { return frames.size(); }
  const Observation2d& at(size_t f, Joint j) const { return points[f][JointIndex(j)]; }
  Observation2d& at(size_t f, Joint j) { return points[f][JointIndex(j)]; }
  void Resize(size_t n);
  Status Validate() const;
};

// Per-frame solve quality written beside the 3D joints.
struct FrameQuality {
  double reprojection_error_px = kNaN;  // RMS over the frame's observed joints.
  int plane_id = -1;                    // Index of the coplanar window the frame was solved in.
  unsigned filled_mask = 0;             // Bit JointIndex(j) set when joint j was filled from the model.
};

// 3D joint trajectories in the world frame (right-handed, +Y up, floor at
// y = 0), metres unless `normalised` (then leg length = 1).
// Rules (Validate): frames strictly increasing; times finite and strictly
// increasing where given; every present position finite; arrays as long as
// `frames`; quality and contact empty or as long as `frames`.
struct JointTrajectories3d {
  std::vector<long long> frames;
  std::vector<double> times_s;                                 // NaN when unknown.
  std::vector<std::array<Eigen::Vector3d, kNumJoints>> positions;  // [frame][joint]; NaN = missing.
  std::array<bool, kNumJoints> has_joint{};
  std::vector<FrameQuality> quality;                           // Optional.
  // Optional: per frame, whether the left and the right foot is planted
  // (retargeting's contacts; contact_l, contact_r in the joints CSV).
  std::vector<std::array<bool, 2>> contact;
  bool normalised = false;                                     // Units: leg length 1 instead of metres.

  size_t num_frames() const { return frames.size(); }
  const Eigen::Vector3d& at(size_t f, Joint j) const { return positions[f][JointIndex(j)]; }
  Eigen::Vector3d& at(size_t f, Joint j) { return positions[f][JointIndex(j)]; }
  void Resize(size_t n);
  Status Validate() const;
};

}  // namespace gaitlift
