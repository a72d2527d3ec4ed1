#include "paper_ga.h"

namespace gaitlift::reconstruct {

StatusOr<JointTrajectories3d> SolvePaperGa(const SolverInput&, const LegReconstructorOptions&,
                                           ReconstructionReport*) {
  return FailedPrecondition("--solver ga: not built yet; use --solver robust");
}

}  // namespace gaitlift::reconstruct
