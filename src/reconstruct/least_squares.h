// A sparse nonlinear least-squares problem and the trust-region minimiser
// the robust solver runs on it; private to the module.
//
// The problem is stated with Ceres's modelling types (cost functions,
// robust losses) and can be handed to ceres::Solve, the reference
// (least_squares_ceres.cc, installed apart: reference_minimiser.h); the
// default minimiser is this file's own. Ceres's sparse path spends most of
// a solve on bookkeeping for general problems (block-sparse Jacobians,
// their J'J by sorted product terms, a fresh CHOLMOD matrix each
// iteration); here the pattern of J'J is found once, each residual block
// adds its small dense J'J straight into it, and one symbolic analysis of a
// supernodal Cholesky (sparse_cholesky.h) serves every iteration. The step is Powell's dogleg (or
// Levenberg-Marquardt) in the metric of J'J's diagonal, with the
// stopping tests Ceres uses (relative cost change, step size, gradient),
// so the two minimisers stop at the same optimum to within those
// tolerances (tests/unit/reconstruct/least_squares_test.cc).
#pragma once

#include <ceres/ceres.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "gaitlift/reconstruct/reference_minimiser.h"

namespace gaitlift::reconstruct {

// A cost function may also say which entries of each parameter block its
// residuals depend on: its Jacobian is zero in the other columns, which
// then stay out of J'J (the own minimiser asks; Ceres does not).
class DependsOnEntries {
 public:
  virtual ~DependsOnEntries() = default;
  virtual uint32_t UsedEntries(int block) const = 0;  // Bit i: entry i of parameter block `block`.
};

class LeastSquaresProblem {
 public:
  enum class Step { kDogleg, kLevenbergMarquardt };
  enum class Minimiser { kOwn, kCeres };
  // How the own minimiser orders its variables for the factorisation: by
  // the blocks' ordering keys as they are, or by approximate minimum degree
  // on the graph of blocks that share a residual (SuiteSparse's AMD, ties
  // broken by the keys), which keeps the fill of links across a sequence
  // (a gait cycle apart) low.
  enum class Ordering { kKeys, kMinimumDegree };
  struct Options {
    Minimiser minimiser = Minimiser::kOwn;
    Ordering ordering = Ordering::kKeys;
    Step step = Step::kDogleg;
    int max_iterations = 50;
    // Threads evaluating the residuals and their normal equations (the own
    // minimiser uses two at most: the residuals fall in two fixed parts by
    // time, summed in the same order for any count).
    int threads = 1;
    // Own minimiser: keep this problem's analysis (per thread, the last
    // few) and take a kept one for a problem of the same structure: the
    // segments of a long input, built alike (the same bytes either way).
    bool reuse_analyses = false;
    double function_tolerance = 1e-6;   // Stop when a step changes the cost by less than this fraction.
    double parameter_tolerance = 1e-7;  // ... or is shorter than this times |x|.
    double gradient_tolerance = 1e-10;  // ... or the gradient's largest entry is below this.
    // ... or (the own minimiser's dogleg, when > 0) when a full Gauss-Newton
    // step, as good as its model predicted (gain ratio >= 0.75), changes the
    // cost by less than this fraction.
    double newton_tolerance = 0.0;
    // Own minimiser's dogleg: a robust loss's negative curvature (Cauchy's,
    // where a residual lies past its scale) is left out of J'J, as Ceres
    // does, which makes the Gauss-Newton steps too short there and the
    // convergence linear. With this, once a full Gauss-Newton step gains
    // more than its model predicted (gain ratio > 1.05), J'J takes that
    // curvature in (Triggs et al.'s correction, its radial factor held at
    // 1/4 or more, so J'J stays positive definite), until a step gains
    // under 0.75 of its prediction or is rejected (docs/benchmarks.md,
    // "The robust losses' curvature").
    bool loss_curvature = true;
  };
  struct Summary {
    enum class Termination { kConvergence, kNoConvergence, kFailure };
    Termination termination = Termination::kFailure;
    int iterations = 0;          // Steps tried (accepted or not).
    double initial_cost = 0.0;   // 1/2 sum of robustified squared residuals.
    double final_cost = 0.0;
    std::string message;         // One line, like Ceres's BriefReport.
    // Own minimiser, reuse_analyses: the analysis of a problem of the same
    // structure solved before on this thread was used.
    bool analysis_reused = false;
  };

  LeastSquaresProblem();
  ~LeastSquaresProblem();
  LeastSquaresProblem(const LeastSquaresProblem&) = delete;
  LeastSquaresProblem& operator=(const LeastSquaresProblem&) = delete;

  // Takes the cost; the loss (may be null) comes from AddLoss. Parameter
  // blocks are registered on first use with the sizes the cost declares.
  // Misuse (a block of over 32 entries, a block used again with another
  // size, more or fewer blocks than the cost declares) is kept, not
  // aborted on: Solve then fails with it as its message, touching nothing.
  void AddResidualBlock(ceres::CostFunction* cost, const ceres::LossFunction* loss,
                        const std::vector<double*>& blocks);
  template <typename... Blocks>
  void AddResidualBlock(ceres::CostFunction* cost, const ceres::LossFunction* loss, Blocks*... blocks) {
    AddResidualBlock(cost, loss, std::vector<double*>{blocks...});
  }
  // Owns the loss for the problem's lifetime.
  const ceres::LossFunction* AddLoss(std::unique_ptr<ceres::LossFunction> loss);
  bool HasParameterBlock(const double* block) const { return index_.count(block) > 0; }
  void SetParameterBlockConstant(double* block);
  // These entries of the block stay as they are (Ceres's SubsetManifold).
  void SetFixedEntries(double* block, const std::vector<int>& entries);

  // Variables are ordered by this key (then by first use) for the sparse
  // Cholesky factorisation (Ordering::kKeys takes that order as it is: a
  // sequence keyed by time keeps J'J banded; kMinimumDegree starts from it).
  // Blocks without a key come last. Either order is taken within two parts,
  // the earlier and later halves by key, and a separator after them, where
  // the problem is large and the separator small (two threads factorise the
  // parts side by side).
  void SetOrderingKey(double* block, double key);

  Summary Solve(const Options& options);

 private:
  struct Block {
    double* x = nullptr;
    int size = 0;
    bool constant = false;
    std::vector<int> fixed;  // Entries held.
    int first_var = -1;      // Variables of the free entries are first_var, first_var + 1, ...
    double key = std::numeric_limits<double>::infinity();
  };
  struct Residual {
    std::unique_ptr<ceres::CostFunction> cost;
    const ceres::LossFunction* loss = nullptr;
    std::vector<int> blocks;
  };
  int BlockOf(double* x, int size);
  // Defined in least_squares_ceres.cc, reached through ReferenceMinimiser.
  Summary SolveWithCeres(const Options& options);
  Summary SolveOwn(const Options& options);

  std::vector<Block> blocks_;
  std::unordered_map<const double*, int> index_;
  std::string misuse_;  // The first misuse found, or empty.
  std::vector<Residual> residuals_;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses_;
  friend class OwnMinimiser;
  friend const ReferenceMinimiser* CeresMinimiser();
};

// What UseReferenceMinimiser installs: Minimiser::kCeres solves call it.
struct ReferenceMinimiser {
  LeastSquaresProblem::Summary (*solve)(LeastSquaresProblem& problem, const LeastSquaresProblem::Options& options);
};

}  // namespace gaitlift::reconstruct
