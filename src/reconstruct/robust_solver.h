// The default solver (see leg_reconstructor.h); private to the module.
#pragma once

#include <memory>

#include "gaitlift/reconstruct/leg_reconstructor.h"

namespace gaitlift::reconstruct {

// Everything a solver needs, prepared once from the tracks and the camera.
struct SolverInput {
  const Tracks2d* tracks = nullptr;
  camera::CameraModel camera;       // With a pose: the given one, or level at the origin.
  bool world_from_extrinsics = false;
  std::array<bool, 2> legs{};       // Leg present (hip, knee, ankle columns).
  bool toe = false, heel = false;   // Both legs' toe / heel columns present.
  // Undistorted ideal pixels, NaN when not observed: [frame][joint].
  std::vector<std::array<Eigen::Vector2d, kNumJoints>> pixels;
  double fps = 30.0;
  double thigh_m = 0.0, shank_m = 0.0;  // Known lengths, or 0.
  // With lengths free: when > 0, the leg's scale (metres, scale from the
  // floor) and the thigh's part of it held at these, so that the segments
  // of one subject share one set of lengths (robust_segments.cc).
  double shared_scale = 0.0, shared_thigh_ratio = 0.0;
  // With the scale from the floor: the leg length the subject's height
  // suggests (Winter's ratios), a prior on the scale; 0 for none.
  double height_leg_m = 0.0;
  // One of a long input's segments (robust_segments.cc): its problems are
  // built alike whatever the stance labels, and the minimiser keeps their
  // analyses for the next segment's.
  bool segment_of_many = false;
};

StatusOr<SolverInput> PrepareInput(const Tracks2d& tracks, const camera::CameraModel& camera,
                                   const LegReconstructorOptions& options);

// Frames [begin, end) of the tracks (robust_segments.cc).
Tracks2d SliceTracks(const Tracks2d& tracks, size_t begin, size_t end);

// Where one segment's solve ended (robust_solver.cc): the same segment
// solved again (the shared limb lengths' second pass) starts from it.
struct SegmentEnd;

// Solves one stretch of frames in one problem (robust_solver.cc), on up to
// `threads` threads (2 at most are used: the initial facings side by side);
// the result does not depend on them. With `end`, where the solve ended is
// kept there, and a solve with a coarse pass stops after it (its report
// has the lengths; the trajectories are the coarse frames'); with `from`
// (an end of the same frames), the solve starts there with `in`'s shared
// lengths and runs only its last stage (the full-rate pass after a coarse
// end).
StatusOr<JointTrajectories3d> SolveRobustSegment(const SolverInput& in, const LegReconstructorOptions& options,
                                                 ReconstructionReport* report, int threads = 1,
                                                 std::shared_ptr<SegmentEnd>* end = nullptr,
                                                 const SegmentEnd* from = nullptr);

// Solves, in overlapping segments of options.segment_s when longer, on up to
// options.num_threads threads (robust_segments.cc); positions in the solver's
// world (metres when lengths are known or the floor gives the scale, else
// leg length 1).
StatusOr<JointTrajectories3d> SolveRobust(const SolverInput& in, const LegReconstructorOptions& options,
                                          ReconstructionReport* report, const ProgressCallback& progress = {});

}  // namespace gaitlift::reconstruct
