// The paper's solver (Pan & Ma 2003): genetic algorithm over the depths and
// the plane normal angles, minimising N = A N1 + B N2, with the plane
// segmentation of section 4.2.
#pragma once

#include "robust_solver.h"

namespace gaitlift::reconstruct {

StatusOr<JointTrajectories3d> SolvePaperGa(const SolverInput& in, const LegReconstructorOptions& options,
                                           ReconstructionReport* report);

}  // namespace gaitlift::reconstruct
