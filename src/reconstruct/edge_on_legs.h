// Starting leg angles where a leg plane is seen edge-on; private to the module.
//
// The solver's start puts each knee and ankle where its ray crosses the leg
// plane. When the plane holds the view ray (a walk towards or away from the
// camera, a loop's stretch that heads at it) there is no crossing: each joint
// lies on its ray at one of two depths, where the ray meets the sphere of the
// thigh about the hip (the knee), then of the shank about that knee (the
// ankle). Up to four poses fit each frame's image equally; which one is the
// walk is a matter of the sequence. The choice here keeps the knee bent the
// way knees bend and takes, over a run of such frames, the poses whose angles
// change most smoothly (a Viterbi pass over the candidates, second order, so
// a thigh swinging through the point where its two depths meet swings on
// instead of bouncing back).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace gaitlift::reconstruct {

// One frame of one leg: the model's hip and leg-plane axes (world, metres) and
// the unit rays from the camera centre to the observed knee and ankle.
struct EdgeOnLegFrame {
  Eigen::Vector3d hip_m, fwd, down;
  Eigen::Vector3d knee_ray, ankle_ray;
};

struct EdgeOnLegOptions {
  double thigh_m = 0.0, shank_m = 0.0;
  double frame_dt_s = 1.0 / 30;
  // Angular speed and acceleration of the leg's angles, 1 sigma: what walking
  // reaches (thigh ~3 rad/s, knee ~8 rad/s at its fastest).
  double rate_rad_s = 6.0;
  double accel_rad_s2 = 60.0;
  // How far a candidate's angles stray with the image's noise, 1 sigma: a
  // ray that grazes its sphere moves its two depths apart fast (1 px at 6 m
  // moves the knee's angle by up to ~0.1 rad there).
  double candidate_sigma_rad = 0.08;
};

// Thigh angle (from the plane's down towards its fwd) and knee flexion (> 0
// bent backwards), radians, for each frame of `run`; `before` and `after`
// are the angles of the frames either side, where they are known.
std::vector<std::array<double, 2>> ChooseEdgeOnLegAngles(const std::vector<EdgeOnLegFrame>& run,
                                                         const Eigen::Vector3d& camera_centre_m,
                                                         const EdgeOnLegOptions& options,
                                                         const std::optional<std::array<double, 2>>& before,
                                                         const std::optional<std::array<double, 2>>& after);

}  // namespace gaitlift::reconstruct
