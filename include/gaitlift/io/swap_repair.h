// Left/right swap repair: 2D trackers (OpenPose, DeepLabCut, ...) swap the
// labels of the two legs when they cross in a side view. Per joint type
// (hip, knee, ankle, heel, toe) the labelling over time is chosen that makes
// both trajectories the smoothest (least squared acceleration, Viterbi over
// "as labelled" / "swapped" per frame, a fixed cost per change of state and
// a small one per swapped frame: the tracker is taken to be right most of
// the time, so a labelling swapped from start to end is left as it is).
// The lower legs (knee, ankle, heel, toe) are first decided together, then
// each joint on its own. Hips seen from the side overlap: a hip swap there
// is invisible in 2D (and harmless), and is repaired only where it shows.
#pragma once

#include <string>
#include <vector>

#include "gaitlift/core/joints.h"
#include "gaitlift/core/types.h"

namespace gaitlift::io {

struct SwapRepairOptions {
  // Costs in units of the sequence's own median squared acceleration (per
  // joint and frame): a change of labelling, and each frame held swapped.
  // Larger = fewer, surer repairs.
  double switch_cost = 8.0;
  double swapped_frame_cost = 0.2;
  double accel_cap = 9.0;  // Each squared acceleration counts at most this much (and a missing one this much).
};

struct SwapRun {
  Joint joint = Joint::kLHip;  // The left joint of the pair (the right one swapped with it).
  size_t first = 0, last = 0;  // Frame indices (not numbers), inclusive.
};

struct SwapRepairReport {
  std::vector<SwapRun> runs;
  std::string Summary(const Tracks2d& tracks) const;  // "" when nothing was swapped.
};

// Swaps the left and right observations back where the tracker swapped them.
void RepairLeftRightSwaps(Tracks2d* tracks, const SwapRepairOptions& options, SwapRepairReport* report);

}  // namespace gaitlift::io
