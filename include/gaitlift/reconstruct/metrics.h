// Accuracy of estimated joints against ground truth: MPJPE, root-relative
// MPJPE, Procrustes-aligned PA-MPJPE and world-aligned WA-MPJPE, in
// millimetres, per joint and overall.
#pragma once

#include <array>
#include <string>

#include "gaitlift/core/types.h"

namespace gaitlift::reconstruct {

struct JointErrors {
  double mpjpe_mm = kNaN;           // Mean Euclidean error.
  double root_relative_mm = kNaN;   // After subtracting each file's root (mid-hip) per frame.
  double pa_mpjpe_mm = kNaN;        // After a per-frame similarity (Procrustes) alignment.
  double wa_mpjpe_mm = kNaN;        // After one rigid alignment (rotation, translation) of the whole sequence.
  size_t count = 0;                 // Joint-frames compared.
};

struct EvalResult {
  JointErrors overall;
  std::array<JointErrors, kNumJoints> per_joint;
  std::array<bool, kNumJoints> evaluated{};  // Joint present in both files.
  size_t frames_truth = 0, frames_estimate = 0, frames_common = 0;
  size_t missing_in_estimate = 0;  // Truth joint-frames (of common frames and joints) the estimate lacks.
  size_t missing_in_truth = 0;     // The other way round.
  bool units_differ = false;       // One file normalised, the other metric.
};

// Compares frames with equal frame numbers, joints present in both (MidHip
// is excluded: it is the root). Fails when nothing can be compared.
StatusOr<EvalResult> Evaluate(const JointTrajectories3d& truth, const JointTrajectories3d& estimate);

std::string FormatEvalTable(const EvalResult& r);
std::string FormatEvalJson(const EvalResult& r);

}  // namespace gaitlift::reconstruct
