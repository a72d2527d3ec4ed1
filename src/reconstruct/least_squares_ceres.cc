// The reference minimiser: a LeastSquaresProblem handed to Ceres Solver
// (reference_minimiser.h says why it lives apart).
#include <ceres/ceres.h>

#include <vector>

#include "least_squares.h"

namespace gaitlift::reconstruct {

LeastSquaresProblem::Summary LeastSquaresProblem::SolveWithCeres(const Options& options) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const Residual& r : residuals_) {
    std::vector<double*> x;
    for (int b : r.blocks) x.push_back(blocks_[b].x);
    // Ceres takes a non-const loss it does not own and does not change.
    problem.AddResidualBlock(r.cost.get(), const_cast<ceres::LossFunction*>(r.loss), x);
  }
  for (const Block& b : blocks_) {
    if (b.constant) {
      problem.SetParameterBlockConstant(b.x);
    } else if (!b.fixed.empty()) {
      problem.SetManifold(b.x, new ceres::SubsetManifold(b.size, b.fixed));
    }
  }
  ceres::Solver::Options so;
  // Configured for this problem: analytic cost functions at the blocks' own
  // sizes, the normal equations factorised by SuiteSparse's CHOLMOD after its
  // fill-reducing (AMD) ordering, one symbolic analysis per solve.
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  }
  so.trust_region_strategy_type = options.step == Step::kDogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  Summary out;
  out.termination = summary.termination_type == ceres::CONVERGENCE ? Summary::Termination::kConvergence
                    : summary.IsSolutionUsable()                   ? Summary::Termination::kNoConvergence
                                                                   : Summary::Termination::kFailure;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.message = summary.BriefReport();
  return out;
}

const ReferenceMinimiser* CeresMinimiser() {
  static const ReferenceMinimiser kCeres{
      [](LeastSquaresProblem& p, const LeastSquaresProblem::Options& o) { return p.SolveWithCeres(o); }};
  return &kCeres;
}

}  // namespace gaitlift::reconstruct
