// 3D leg motion from 2D tracks and a calibrated camera.
//
// Two solvers share these options and the report:
// - kRobust (default): a maximum-likelihood fit of a two-leg stick model to
//   every pixel observation at once (robust Cauchy loss; stated with Ceres's
//   cost functions, minimised by gaitlift's own sparse trust-region solver,
//   or Ceres's with ceres_minimiser). Both legs
//   swing in near-vertical planes that share the pelvis heading and are
//   joined by a rigid pelvis; the heading is a smooth piecewise-linear
//   function of time over overlapping windows, so windows agree where they
//   meet; limb lengths are constant over the sequence; the hip path and
//   joint angles are smooth (Gaussian priors on second differences).
//   Occluded points are filled from the model and flagged.
// - kGa: the paper's method (Pan & Ma 2003), see paper_ga.h.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/types.h"
#include "gaitlift/reconstruct/quality.h"

namespace gaitlift::reconstruct {

enum class SolverKind { kRobust, kGa };

struct LegReconstructorOptions {
  // The defaults of hip_accel_m_s2 and floor_change_m when left at 0.
  static constexpr double kHipAccelKnownLengthsM_S2 = 3.6, kHipAccelFloorScaleM_S2 = 3.0;
  static constexpr double kFloorChangeKnownLengthsM = 0.00125, kFloorChangeFloorScaleM = 0.002;
  // With known lengths, a floor whose level rises or falls by kSlopedFloorRiseM
  // or more over the walk (a line fitted to the first stage's windows) has
  // its change held at kFloorChangeSlopedM instead: level floors are found to
  // rise 0.2-1.3 cm (median; up to 6 cm seen from 2.5 m), a 2 % ramp 4-8 cm.
  static constexpr double kSlopedFloorRiseM = 0.02, kFloorChangeSlopedM = 0.003;
  SolverKind solver = SolverKind::kRobust;
  // Limb lengths in metres. Both or neither; given --height they come from
  // Winter's segment ratios (thigh 0.245 H, shank 0.246 H: gaitlift/core/anthropometry.h).
  std::optional<double> thigh_m, shank_m;
  std::optional<double> height_m;
  bool normalise = false;            // Output leg length 1 instead of metres.
  double noise_px = 1.0;             // Expected pixel noise (sets the weight of the priors).
  double robust_loss_px = 3.0;       // Cauchy scale: residuals beyond this are down-weighted.
  double window_s = 0.5;             // Length of a heading window; neighbours overlap by half.
  double max_tilt_deg = 5.0;         // Prior on the leg plane's tilt from vertical (1 sigma).
  // Its mean: negative brings the feet in under the body. Measured on the
  // mocap walks here, hip-to-ankle tilts are 3-4 deg inwards (CMU, Bandai),
  // 0 (SFU); -3 lowered MPJPE at 1 px by 0.7 mm on average over them.
  double tilt_mean_deg = -3.0;
  // Prior on the two legs' mean tilt about tilt_mean_deg (the stance width),
  // 1 sigma near the mean, while each leg's own max_tilt_deg leaves their
  // difference free to follow the pelvis swaying over the stance foot.
  // Independent legs alone hold the mean to 5 / sqrt(2) = 3.5 deg; what this
  // adds has a Cauchy loss (a wide stance escapes it), and max_tilt_deg /
  // sqrt(2) or more adds nothing. 2 lowered MPJPE at 1 px (see robust_solver.cc).
  double stance_width_deg = 2.0;
  // Prior on the walk's own stance about tilt_mean_deg: one angle for the
  // whole walk on which the tilt and stance-width priors centre, found from
  // stage 1 on (1 sigma; 0 = held at tilt_mean_deg). Stances differ by walk:
  // the turning walks here stand 0-4 deg outwards, the straight ones 1-3
  // inwards (docs/benchmarks.md, "The walk's own stance").
  double walk_stance_deg = 1.0;
  // In single support the stance leg tilts further in than the swing leg
  // (the hip over the foot, the swing leg hanging out): by 3.3-7.5 deg in
  // the mocap walks here. Frame by frame the legs' tilts part where one leg
  // stands alone (smoothed over 0.25 s either side: 6.5 deg of the 9 on
  // average over single support), the stance leg in, the swing leg out, by
  // one angle for the walk, found where the images show it and held about
  // this at 3 deg, 1 sigma, where they do not (0 = off). Side on it is the
  // pelvis's sway along the view ray (docs/benchmarks.md, "The pelvis sways
  // frame by frame").
  double stance_tilt_deg = 9.0;
  double leg_yaw_deg = 5.0;         // Prior on a leg plane's turn from the pelvis heading plus the leg's splay (1 sigma).
  // Prior on each leg's splay, its plane's mean turn outwards from the
  // pelvis heading over the sequence (1 sigma; 0 = no splay). Real legs
  // splay by 10-20 degrees on turning walks and round a bend, and other
  // skeletons' joint axes add their own.
  double splay_deg = 20.0;
  double pelvis_yaw_deg = 10.0;      // Prior on the pelvis's turn from the heading (1 sigma).
  double travel_heading_deg = 0.0;   // Prior: the heading follows the hips' travel (1 sigma; 0 = off).
  // Prior on the pelvis's obliquity (1 sigma). The mocap walks here roll
  // with SD 2-4 deg, but 10 rather than 5 lets the hips take up what the stick
  // model misses: MPJPE at 1 px 19.4 -> 18.9 mm over the six clips (ccrig_007
  // at 60 deg, whose pelvis rolls most, 25.4 -> 23.5), at 2 px and with
  // dropouts and mistracks lower too.
  double pelvis_roll_deg = 10.0;
  // Smoothness of the mid-hip path (1 sigma of acceleration, m/s^2). 0 (the
  // default): 3.6 with the limb lengths known, 3 with the scale from the
  // floor, where 3.6 made every tune set worse (docs/benchmarks.md, "The
  // floor held closer, the mid-hip freer").
  double hip_accel_m_s2 = 0.0;
  // From the solve's second stage on, the mid-hip's horizontal acceleration
  // is held about an inverted pendulum's over the stance ankles, g / h times
  // its offset from them, h this many leg lengths (0 = about zero). The
  // walks here carry the mid-hip 0.91-0.98 leg lengths above the stance
  // ankle; the pendulum follows their sway (docs/benchmarks.md, "The mid-hip
  // as an inverted pendulum").
  double pendulum_legs = 0.95;
  double joint_accel_rad_s2 = 60.0;  // Smoothness of the joint angles (1 sigma of angular acceleration).
  // Smoothness of the pelvis's yaw and roll (1 sigma of angular
  // acceleration). Held as loosely as the legs' joints (60), the pelvis's
  // yaw took up the hips' pixel noise frame by frame, and the pelvis widened
  // to make that cheap (by 15-30 mm at 1 px, 30-45 at 2 px, side on); the
  // mocap pelvises here turn at 3-30 rad/s^2 RMS. From the solve's second
  // stage on (docs/benchmarks.md, "The pelvis's turn held smooth").
  double pelvis_accel_rad_s2 = 5.0;
  double floor_sigma_m = 0.02;       // How closely the stance ankle keeps its height (extrinsics known).
  // ... and below that height, with known limb lengths (0: as above; with
  // the scale from the floor it moved the scale). The lower ankle's height sits on
  // its lowest through stance and rises off it at heel-off: within 5 mm of it
  // on the Bandai turns, 6-17 mm above it on CMU and SFU, never below
  // (docs/benchmarks.md, "The stance ankle held closer below the floor").
  double floor_below_sigma_m = 0.01;
  // A leg partly seen, or seen within ~50 deg of head-on, repeats its angles
  // one gait cycle away (1 sigma; 0 = off). 7 rather than 10: on the turning
  // walk (1 px, seeds 1, 2, 3, 7) the worst 25.5 -> 23.8 mm, elsewhere
  // within +0.9 / -0.3 mm, the means over 2 px, drops and in image the same.
  double cycle_sigma_deg = 7.0;
  // The two thighs' angles sum to about their median (the pelvis's posture),
  // 1 sigma, where the legs are seen within ~50 deg of head-on (0 = off).
  double thigh_sum_sigma_deg = 10.0;
  // The foot's angle to the shank (toe, heel) keeps near its median, 1 sigma
  // (Cauchy), where the leg is seen within ~50 deg of head-on, rising to full
  // weight head-on: there a foot can take its mirror image about the view ray
  // (0 = off).
  double foot_angle_sigma_deg = 10.0;
  double stance_slip_m_s = 0.2;      // How fast a stance ankle may slide (1 sigma, Cauchy; 0 = no stance prior).
  // With known lengths, the toes tracked and extrinsics: the lower toe keeps
  // its own height over the floor (1 sigma above, half below; 0 = off). The
  // heel rises late in stance and the ankle with it, the toe stays: the
  // feet-tracked turns 25.6 -> 24.9 mm (docs/benchmarks.md, "The lowest toe
  // on the floor").
  double toe_floor_sigma_m = 0.03;
  // How much that height may drift from one window to the next (1 sigma,
  // m). 0 (the default): 1.25 mm with the limb lengths known (3 mm where the
  // floor slopes, below), 2 mm with the scale from the floor (as the mid-hip's
  // acceleration above).
  double floor_change_m = 0.0;
  double floor_level_m = 0.03;       // How far it may be from the known floor (extrinsics, scale from the floor).
  // With --thigh/--shank: the thigh's share of the leg may move from the
  // given lengths' by this fraction of it (1 sigma; 0 = held exactly), the
  // leg's length staying as given. For a 2D detector whose joint centres sit
  // elsewhere than the measured skeleton's: held exactly, a bone that looks
  // shorter than it is can only turn out of the image (docs/benchmarks.md,
  // "The detector model's bias, understood").
  double thigh_ratio_sigma = 0.0;
  int max_iterations = 60;
  bool ceres_minimiser = false;      // Ceres's trust-region minimiser (the reference) instead of gaitlift's own.
  bool factor_in_time_order = false; // The own minimiser eliminates frame by frame instead of by minimum degree.
  int num_threads = 1;               // Segments solved in parallel; results are identical for any count.
  double segment_s = 30.0;           // Long sequences are solved in segments this long (1 s overlaps).
  std::uint64_t seed = 1;            // For the GA.
  int ga_generations = 150;          // GA: generations at most for a new plane.
  double ga_stop_error = 2e-3;       // GA: the preset error that stops the search.
  double ga_split_error = 0.02;      // GA: a plane grows while its error stays below this (or 3x its start).
  QualityOptions quality;            // What the fit must meet to be a walking person (quality.h).
  Status Validate() const;
};

struct ReconstructionReport {
  enum class Termination { kConverged, kNoConvergence, kFailure };
  Termination termination = Termination::kFailure;
  std::string message = "ReconstructLegs() was not called.";
  std::string solver;
  size_t frames = 0;                  // Frames solved.
  size_t input_frames = 0;            // Frames in the tracks (some may be left out: unseen, another person).
  size_t windows = 0;                 // Planes (GA) or heading windows (robust).
  size_t observations = 0;            // Pixel observations used.
  size_t filled = 0;                  // Joint-frames filled from the model.
  size_t outliers = 0;                // Observations with residual > 5 sigma after the fit.
  double rms_reprojection_error_px = 0.0;  // Over inlying observations.
  double final_cost = 0.0;            // The robust solver's objective at its solution (segments summed).
  double camera_height_m = kNaN;      // Without extrinsics: the level camera's height over the floor found.
  double thigh_m = 0.0, shank_m = 0.0;     // Limb lengths used or found (normalised units if normalised).
  double pelvis_width_m = 0.0;
  // Known lengths with extrinsics: how far the floor the fit found rises over
  // the walk (a line through its windows' levels; segments: the largest).
  double floor_rise_m = kNaN;
  bool metric = false;                // Output in metres (else normalised, leg length 1).
  std::string scale_source;           // "given lengths", "height", "floor", "normalised".
  std::string world_source;           // "camera extrinsics" or "level camera assumed".
  double seconds = 0.0;
  size_t generations_total = 0;       // GA generations over all planes.
  bool needs_floor = false;           // Positions are camera-levelled; the floor comes from the feet.
  size_t subject_changes = 0;         // Identity switches found in the tracks (the longest stretch is solved).
  QualityReport quality;              // The gate's measures; quality.passed() says whether it is a walking person.
  std::vector<std::string> warnings;
  std::string BriefReport() const;
};

// Called as long inputs' segments are solved (done, total); from the solver
// threads, one call at a time.
using ProgressCallback = std::function<void(size_t done, size_t total)>;

StatusOr<JointTrajectories3d> ReconstructLegs(const Tracks2d& tracks, const camera::CameraModel& camera,
                                              const LegReconstructorOptions& options,
                                              ReconstructionReport* report, const ProgressCallback& progress = {});

}  // namespace gaitlift::reconstruct
