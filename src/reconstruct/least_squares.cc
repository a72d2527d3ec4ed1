#include "least_squares.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "sparse_cholesky.h"

namespace gaitlift::reconstruct {

LeastSquaresProblem::LeastSquaresProblem() = default;
LeastSquaresProblem::~LeastSquaresProblem() = default;

int LeastSquaresProblem::BlockOf(double* x, int size) {
  const auto [it, added] = index_.emplace(x, static_cast<int>(blocks_.size()));
  if (added) {
    Block b;
    b.x = x;
    b.size = size;
    blocks_.push_back(std::move(b));
  }
  return it->second;
}

void LeastSquaresProblem::AddResidualBlock(ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                           const std::vector<double*>& blocks) {
  Residual r;
  r.cost.reset(cost);
  r.loss = loss;
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  for (size_t i = 0; i < blocks.size(); ++i) r.blocks.push_back(BlockOf(blocks[i], sizes[i]));
  residuals_.push_back(std::move(r));
}

const ceres::LossFunction* LeastSquaresProblem::AddLoss(std::unique_ptr<ceres::LossFunction> loss) {
  losses_.push_back(std::move(loss));
  return losses_.back().get();
}

void LeastSquaresProblem::SetOrderingKey(double* block, double key) {
  const auto it = index_.find(block);
  if (it != index_.end()) blocks_[it->second].key = key;
}

void LeastSquaresProblem::SetParameterBlockConstant(double* block) { blocks_[index_.at(block)].constant = true; }

void LeastSquaresProblem::SetFixedEntries(double* block, const std::vector<int>& entries) {
  std::vector<int>& fixed = blocks_[index_.at(block)].fixed;
  fixed = entries;
  std::sort(fixed.begin(), fixed.end());
  fixed.erase(std::unique(fixed.begin(), fixed.end()), fixed.end());
}

LeastSquaresProblem::Summary LeastSquaresProblem::Solve(const Options& options) {
  return options.minimiser == Minimiser::kCeres ? SolveWithCeres(options) : SolveOwn(options);
}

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
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.trust_region_strategy_type =
      options.step == Step::kDogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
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
                    : summary.IsSolutionUsable()                  ? Summary::Termination::kNoConvergence
                                                                  : Summary::Termination::kFailure;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.message = summary.BriefReport();
  return out;
}

// The minimiser: variables are the free entries of the non-constant blocks.
class OwnMinimiser {
 public:
  using Summary = LeastSquaresProblem::Summary;
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  OwnMinimiser(LeastSquaresProblem& p, const LeastSquaresProblem::Options& o) : p_(p), o_(o) {}

  Summary Run();

 private:
  struct Layout {  // Of one residual block.
    int rows = 0;
    int residual_offset = 0;  // Into r_.
    int local_offset = 0;     // Into vars_ (its variables, block by block).
    int locals = 0;
    int pair_offset = 0;      // Into pairs_ (H offsets of its locals' lower triangle).
  };
  void Analyse();
  // The cost at the blocks' current values; with `linearise`, also the
  // robustified Jacobian's J'J into h_ and J'r into g_. Infinity when a
  // cost function fails or gives a non-finite value.
  double Evaluate(bool linearise);
  void Gather(Eigen::VectorXd* x) const;
  void Scatter(const Eigen::VectorXd& x);
  // Solves (H + mu D^2) step = -g; false when the factorisation fails.
  bool SolveDamped(double mu, Eigen::VectorXd* step);
  Eigen::VectorXd Dogleg(double radius) const;

  LeastSquaresProblem& p_;
  const LeastSquaresProblem::Options& o_;
  int num_vars_ = 0;
  std::vector<Layout> layout_;
  std::vector<int> vars_;    // Per residual, per local column: the variable,
  std::vector<int> source_, stride_;  // where its column starts in the cost's Jacobians and their row stride.
  std::vector<int> pairs_;   // Per residual, per local pair (i >= j): offset into h_'s values.
  std::vector<int> diag_;    // Offset of each variable's diagonal entry.
  int max_rows_ = 0, max_params_ = 0, max_locals_ = 0;
  std::vector<int> free_;  // Free entries per block.
  SparseMatrix h_;           // Lower triangle of J'J.
  Eigen::VectorXd g_, d2_;   // J'r; the clamped diagonal of J'J (the metric).
  Eigen::VectorXd gn_, cauchy_;  // The dogleg's two steps (in variables).
  SupernodalCholesky cholesky_;
  Eigen::VectorXd diag_values_;
  bool analysed_ = false;
  // Scratch.
  std::vector<double> r_, jac_, local_;
  std::vector<double*> jac_ptrs_;
  std::vector<const double*> x_ptrs_;
};

void OwnMinimiser::Analyse() {
  std::vector<LeastSquaresProblem::Block>& blocks = p_.blocks_;
  std::vector<int> order(blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return blocks[a].key < blocks[b].key; });
  free_.assign(blocks.size(), 0);
  for (int i : order) {
    LeastSquaresProblem::Block& b = blocks[i];
    b.first_var = -1;
    if (b.constant || static_cast<int>(b.fixed.size()) == b.size) continue;
    b.first_var = num_vars_;
    free_[i] = b.size - static_cast<int>(b.fixed.size());
    num_vars_ += free_[i];
  }
  // J'J's upper triangle, block by block: per block B, the earlier blocks
  // that share a residual with it.
  std::vector<std::vector<int>> before(blocks.size());
  layout_.resize(p_.residuals_.size());
  int rows = 0;
  size_t num_locals = 0, num_pairs = 0;
  std::vector<int> var_blocks;
  for (size_t i = 0; i < p_.residuals_.size(); ++i) {
    const LeastSquaresProblem::Residual& res = p_.residuals_[i];
    Layout& l = layout_[i];
    l.rows = res.cost->num_residuals();
    l.residual_offset = rows;
    rows += l.rows;
    int params = 0;
    size_t locals = 0;
    var_blocks.clear();
    for (int bi : res.blocks) {
      params += blocks[bi].size;
      if (blocks[bi].first_var < 0) continue;
      var_blocks.push_back(bi);
      locals += static_cast<size_t>(free_[bi]);
    }
    num_locals += locals;
    num_pairs += locals * (locals + 1) / 2;
    max_rows_ = std::max(max_rows_, l.rows);
    max_params_ = std::max(max_params_, params);
    max_locals_ = std::max(max_locals_, static_cast<int>(locals));
    for (int x : var_blocks) {
      for (int y : var_blocks) {
        if (blocks[x].first_var < blocks[y].first_var) before[y].push_back(x);
      }
    }
  }
  r_.assign(rows, 0.0);
  // Column c of block B holds each earlier block's rows in variable order,
  // then B's own rows up to c; run[B][k] is where before[B][k]'s rows start,
  // own[B] where B's do.
  auto by_var = [&](int x, int y) { return blocks[x].first_var < blocks[y].first_var; };
  std::vector<std::vector<int>> run(blocks.size());
  std::vector<int> own(blocks.size(), 0);
  std::vector<int> outer(num_vars_ + 1, 0);
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    if (blocks[bi].first_var < 0) continue;
    std::vector<int>& bef = before[bi];
    std::sort(bef.begin(), bef.end(), by_var);
    bef.erase(std::unique(bef.begin(), bef.end()), bef.end());
    run[bi].resize(bef.size());
    int above = 0;
    for (size_t k = 0; k < bef.size(); ++k) {
      run[bi][k] = above;
      above += free_[bef[k]];
    }
    own[bi] = above;
    for (int c = 0; c < free_[bi]; ++c) outer[blocks[bi].first_var + c + 1] = above + c + 1;
  }
  for (int c = 0; c < num_vars_; ++c) outer[c + 1] += outer[c];
  std::vector<int> inner(outer[num_vars_]);
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    const int first = blocks[bi].first_var;
    if (first < 0) continue;
    for (int c = 0; c < free_[bi]; ++c) {
      int o = outer[first + c];
      for (int x : before[bi]) {
        for (int r = 0; r < free_[x]; ++r) inner[o++] = blocks[x].first_var + r;
      }
      for (int r = first; r <= first + c; ++r) inner[o++] = r;
    }
  }
  std::vector<double> values(inner.size(), 0.0);
  h_ = Eigen::Map<const SparseMatrix>(num_vars_, num_vars_, static_cast<int>(inner.size()), outer.data(),
                                      inner.data(), values.data());
  const int* out = h_.outerIndexPtr();
  diag_.resize(num_vars_);
  for (int c = 0; c < num_vars_; ++c) diag_[c] = out[c + 1] - 1;
  // Each residual's local columns (its free entries, block by block) and
  // the offsets of their pairs in H.
  vars_.reserve(num_locals);
  pairs_.reserve(num_pairs);
  std::vector<int> local_block, local_index, rb;
  std::vector<int> start;  // Per pair of the residual's blocks (row block, column block): where the row block's run starts.
  for (size_t i = 0; i < p_.residuals_.size(); ++i) {
    const LeastSquaresProblem::Residual& res = p_.residuals_[i];
    Layout& l = layout_[i];
    l.local_offset = static_cast<int>(vars_.size());
    local_block.clear();
    local_index.clear();
    rb.clear();
    const auto* depends = dynamic_cast<const DependsOnEntries*>(res.cost.get());
    int native = 0;  // Where the block's Jacobian starts in the cost's output.
    for (size_t k = 0; k < res.blocks.size(); ++k) {
      const int bi = res.blocks[k];
      const LeastSquaresProblem::Block& b = blocks[bi];
      const int base = native;
      native += b.size * l.rows;
      if (b.first_var < 0) continue;
      const int which = static_cast<int>(rb.size());
      rb.push_back(bi);
      const uint32_t used = depends != nullptr ? depends->UsedEntries(static_cast<int>(k)) : ~0u;
      int free_index = 0;
      for (int e = 0; e < b.size; ++e) {
        if (std::binary_search(b.fixed.begin(), b.fixed.end(), e)) continue;
        if (used >> e & 1u) {
          vars_.push_back(b.first_var + free_index);
          local_block.push_back(which);
          local_index.push_back(free_index);
          source_.push_back(base + e);
          stride_.push_back(b.size);
        }
        ++free_index;
      }
    }
    const int nb = static_cast<int>(rb.size());
    start.assign(static_cast<size_t>(nb) * nb, 0);
    for (int x = 0; x < nb; ++x) {
      for (int y = 0; y < nb; ++y) {
        if (rb[x] == rb[y]) {
          start[x * nb + y] = own[rb[y]];
        } else if (blocks[rb[x]].first_var < blocks[rb[y]].first_var) {
          const std::vector<int>& bef = before[rb[y]];
          const auto it = std::lower_bound(bef.begin(), bef.end(), rb[x], by_var);
          start[x * nb + y] = run[rb[y]][static_cast<size_t>(it - bef.begin())];
        }
      }
    }
    l.locals = static_cast<int>(vars_.size()) - l.local_offset;
    l.pair_offset = static_cast<int>(pairs_.size());
    const int* v = vars_.data() + l.local_offset;
    for (int a = 0; a < l.locals; ++a) {
      for (int c = 0; c <= a; ++c) {
        int row = a, col = c;  // Row variable <= column variable.
        if (v[row] > v[col]) std::swap(row, col);
        pairs_.push_back(out[v[col]] + start[local_block[row] * nb + local_block[col]] + local_index[row]);
      }
    }
  }
  // The factorisation takes the lower triangle: the same entries, by columns of it.
  {
    const int* in = h_.innerIndexPtr();
    const int nnz = static_cast<int>(h_.nonZeros());
    std::vector<int> lo_outer(num_vars_ + 1, 0), lo_inner(nnz), to_lower(nnz);
    for (int p = 0; p < nnz; ++p) ++lo_outer[in[p] + 1];
    for (int c = 0; c < num_vars_; ++c) lo_outer[c + 1] += lo_outer[c];
    std::vector<int> fill(num_vars_, 0);
    for (int c = 0; c < num_vars_; ++c) {
      for (int p = out[c]; p < out[c + 1]; ++p) {
        const int q = lo_outer[in[p]] + fill[in[p]]++;
        lo_inner[q] = c;
        to_lower[p] = q;
      }
    }
    for (int& q : pairs_) q = to_lower[q];
    for (int c = 0; c < num_vars_; ++c) diag_[c] = lo_outer[c];
    std::vector<double> zeros(nnz, 0.0);
    h_ = Eigen::Map<const SparseMatrix>(num_vars_, num_vars_, nnz, lo_outer.data(), lo_inner.data(), zeros.data());
  }
  jac_.assign(static_cast<size_t>(max_rows_) * max_params_, 0.0);
  local_.assign(static_cast<size_t>(max_rows_) * max_locals_, 0.0);
  g_.setZero(num_vars_);
  d2_.setZero(num_vars_);
  diag_values_.resize(num_vars_);
}

void OwnMinimiser::Gather(Eigen::VectorXd* x) const {
  x->resize(num_vars_);
  for (const LeastSquaresProblem::Block& b : p_.blocks_) {
    if (b.first_var < 0) continue;
    int v = b.first_var;
    for (int e = 0; e < b.size; ++e) {
      if (!std::binary_search(b.fixed.begin(), b.fixed.end(), e)) (*x)[v++] = b.x[e];
    }
  }
}

void OwnMinimiser::Scatter(const Eigen::VectorXd& x) {
  for (LeastSquaresProblem::Block& b : p_.blocks_) {
    if (b.first_var < 0) continue;
    int v = b.first_var;
    for (int e = 0; e < b.size; ++e) {
      if (!std::binary_search(b.fixed.begin(), b.fixed.end(), e)) b.x[e] = x[v++];
    }
  }
}

// Adds a residual block's J'J (lower triangle, at its pair offsets) and J'r
// to the normal equations; J is column-major with kRows rows (0: m rows,
// not known at compile time, which is slower).
template <int kRows>
void AddNormal(const double* J, const double* r, int n, const int* vars, const int* pairs, double* h, double* g,
               int m = kRows) {
  const int rows = kRows > 0 ? kRows : m;
  for (int a = 0; a < n; ++a) {
    const double* ja = J + a * rows;
    double ga = 0.0;
    for (int row = 0; row < rows; ++row) ga += ja[row] * r[row];
    g[vars[a]] += ga;
    for (int b = 0; b <= a; ++b) {
      const double* jb = J + b * rows;
      double dot = 0.0;
      for (int row = 0; row < rows; ++row) dot += ja[row] * jb[row];
      h[*pairs++] += dot;
    }
  }
}

double OwnMinimiser::Evaluate(bool linearise) {
  double cost = 0.0;
  double* h = h_.valuePtr();
  if (linearise) {
    std::fill(h, h + h_.nonZeros(), 0.0);
    g_.setZero();
  }
  for (size_t i = 0; i < p_.residuals_.size(); ++i) {
    const LeastSquaresProblem::Residual& res = p_.residuals_[i];
    const Layout& l = layout_[i];
    const size_t nb = res.blocks.size();
    x_ptrs_.resize(nb);
    jac_ptrs_.resize(nb);
    int col = 0;
    for (size_t k = 0; k < nb; ++k) {
      const LeastSquaresProblem::Block& b = p_.blocks_[res.blocks[k]];
      x_ptrs_[k] = b.x;
      jac_ptrs_[k] = b.first_var >= 0 ? jac_.data() + static_cast<size_t>(col) * l.rows : nullptr;
      col += b.size;
    }
    double* r = r_.data() + l.residual_offset;
    const bool want = linearise && l.locals > 0;
    if (!res.cost->Evaluate(x_ptrs_.data(), r, want ? jac_ptrs_.data() : nullptr)) {
      return std::numeric_limits<double>::infinity();
    }
    double s = 0.0;
    for (int k = 0; k < l.rows; ++k) s += r[k] * r[k];
    double rho[3] = {s, 1.0, 0.0};
    if (res.loss != nullptr) res.loss->Evaluate(s, rho);
    if (!std::isfinite(rho[0])) return std::numeric_limits<double>::infinity();
    cost += 0.5 * rho[0];
    if (!want) continue;
    // The robust loss as a rescaled residual and Jacobian (Triggs et al.,
    // Bundle Adjustment - A Modern Synthesis, 2000, sec. 4.3; Ceres's form).
    double scale = 1.0, alpha_sq = 0.0;
    if (res.loss != nullptr) {
      scale = std::sqrt(std::max(rho[1], 0.0));
      if (s > 0.0 && rho[2] > 0.0 && rho[1] > 0.0) {
        const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * s * rho[2] / rho[1]);
        alpha_sq = alpha / s;
      }
    }
    // Local dense Jacobian, rows x locals, column-major.
    const int m = l.rows, n = l.locals;
    double* J = local_.data();
    const int* src = source_.data() + l.local_offset;
    const int* stride = stride_.data() + l.local_offset;
    for (int c = 0; c < n; ++c) {
      const double* jc = jac_.data() + src[c];
      for (int row = 0; row < m; ++row) J[c * m + row] = jc[row * stride[c]];
    }
    Eigen::Map<Eigen::MatrixXd> Jm(J, m, n);
    Eigen::Map<Eigen::VectorXd> rv(r, m);
    if (alpha_sq != 0.0) {
      const Eigen::RowVectorXd rtj = rv.transpose() * Jm;
      Jm.noalias() -= alpha_sq * rv * rtj;
    }
    if (res.loss != nullptr) {
      Jm *= scale;
      rv *= scale / (1.0 - alpha_sq * s);
    }
    const int* vars = vars_.data() + l.local_offset;
    const int* pairs = pairs_.data() + l.pair_offset;
    switch (m) {  // The solver's residual blocks have 1, 2, 5, 6 or 10 rows.
      case 1: AddNormal<1>(J, r, n, vars, pairs, h, g_.data()); break;
      case 2: AddNormal<2>(J, r, n, vars, pairs, h, g_.data()); break;
      case 5: AddNormal<5>(J, r, n, vars, pairs, h, g_.data()); break;
      case 6: AddNormal<6>(J, r, n, vars, pairs, h, g_.data()); break;
      case 10: AddNormal<10>(J, r, n, vars, pairs, h, g_.data()); break;
      default: AddNormal<0>(J, r, n, vars, pairs, h, g_.data(), m); break;
    }
  }
  if (linearise) {
    for (int v = 0; v < num_vars_; ++v) d2_[v] = std::clamp(h[diag_[v]], 1e-6, 1e32);
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

bool OwnMinimiser::SolveDamped(double mu, Eigen::VectorXd* step) {
  // Damped in place; the diagonal is restored after.
  double* v = h_.valuePtr();
  for (int c = 0; c < num_vars_; ++c) {
    diag_values_[c] = v[diag_[c]];
    v[diag_[c]] += mu * d2_[c];
  }
  if (!analysed_) {
    cholesky_.Analyse(num_vars_, h_.outerIndexPtr(), h_.innerIndexPtr());
    analysed_ = true;
  }
  const bool ok = cholesky_.Factorise(v);
  for (int c = 0; c < num_vars_; ++c) v[diag_[c]] = diag_values_[c];
  if (!ok) return false;
  *step = -g_;
  cholesky_.Solve(step);
  return step->allFinite();
}

// Powell's dogleg in the metric D = sqrt(diag(J'J)): the Gauss-Newton step
// when it lies inside the trust region, else the steepest-descent (Cauchy)
// step cut to the region, else the point where the path between them
// leaves it.
Eigen::VectorXd OwnMinimiser::Dogleg(double radius) const {
  const Eigen::VectorXd d = d2_.cwiseSqrt();
  const double gn_norm = (d.cwiseProduct(gn_)).norm();
  if (gn_norm <= radius) return gn_;
  const double c_norm = (d.cwiseProduct(cauchy_)).norm();
  if (c_norm >= radius) return cauchy_ * (radius / c_norm);
  // |D (c + t (gn - c))| = radius, t in [0, 1].
  const Eigen::VectorXd a = d.cwiseProduct(cauchy_), b = d.cwiseProduct(gn_ - cauchy_);
  const double bb = b.squaredNorm(), ab = a.dot(b), aa = a.squaredNorm();
  const double t = (-ab + std::sqrt(std::max(0.0, ab * ab - bb * (aa - radius * radius)))) / bb;
  return cauchy_ + t * (gn_ - cauchy_);
}

OwnMinimiser::Summary OwnMinimiser::Run() {
  Summary sum;
  Analyse();
  double cost = Evaluate(true);
  sum.initial_cost = sum.final_cost = cost;
  if (!std::isfinite(cost)) {
    sum.message = "the initial point's cost is not finite";
    return sum;
  }
  if (num_vars_ == 0) {
    sum.termination = Summary::Termination::kConvergence;
    sum.message = "no variables";
    return sum;
  }
  const bool dogleg = o_.step == LeastSquaresProblem::Step::kDogleg;
  double radius = 1e4, decrease = 2.0;  // Ceres's initial trust region radius.
  double mu = 1e-8;                      // The dogleg's Gauss-Newton damping, raised if singular.
  Eigen::VectorXd x, x_new, step;
  Gather(&x);
  bool linearised = true;  // The dogleg's two steps are for the current point.
  const char* why = "iteration limit";
  sum.termination = Summary::Termination::kNoConvergence;
  int failures = 0;
  while (sum.iterations < o_.max_iterations) {
    if (g_.lpNorm<Eigen::Infinity>() <= o_.gradient_tolerance) {
      sum.termination = Summary::Termination::kConvergence;
      why = "gradient tolerance";
      break;
    }
    if (dogleg) {
      if (linearised) {
        while (!SolveDamped(mu, &gn_)) {
          mu *= 10.0;
          if (mu > 1e8) break;
        }
        if (mu > 1e8) {
          why = "singular system";
          sum.termination = Summary::Termination::kFailure;
          break;
        }
        // Steepest descent in the metric: -alpha D^-2 g, alpha minimising the model.
        const Eigen::VectorXd v = g_.cwiseQuotient(d2_);
        const Eigen::VectorXd hv = h_.selfadjointView<Eigen::Lower>() * v;
        const double alpha = g_.dot(v) / std::max(v.dot(hv), 1e-300);
        cauchy_ = -alpha * v;
        linearised = false;
      }
      step = Dogleg(radius);
    } else if (!SolveDamped(1.0 / radius, &step)) {
      radius /= decrease;
      decrease *= 2.0;
      if (++failures > 20) {
        why = "singular system";
        sum.termination = Summary::Termination::kFailure;
        break;
      }
      continue;
    }
    ++sum.iterations;
    if (step.norm() <= o_.parameter_tolerance * (x.norm() + o_.parameter_tolerance)) {
      sum.termination = Summary::Termination::kConvergence;
      why = "parameter tolerance";
      break;
    }
    const Eigen::VectorXd hs = h_.selfadjointView<Eigen::Lower>() * step;
    const double predicted = -(g_.dot(step) + 0.5 * step.dot(hs));
    x_new = x + step;
    Scatter(x_new);
    const double new_cost = Evaluate(false);
    const double change = cost - new_cost;
    const double quality = predicted > 0.0 ? change / predicted : -1.0;
    if (std::isfinite(new_cost) && std::abs(change) <= o_.function_tolerance * cost) {
      if (change < 0.0) Scatter(x);
      else cost = new_cost;
      sum.termination = Summary::Termination::kConvergence;
      why = "function tolerance";
      break;
    }
    if (std::isfinite(new_cost) && quality > 1e-3) {  // Accepted.
      x.swap(x_new);
      cost = new_cost;
      if (dogleg) {
        const double step_norm = (d2_.cwiseSqrt().cwiseProduct(step)).norm();
        if (quality > 0.75) radius = std::max(radius, 3.0 * step_norm);
        else if (quality < 0.25) radius *= 0.5;
        mu = std::max(1e-8, mu / 10.0);
      } else {
        radius /= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * quality - 1.0, 3));
        decrease = 2.0;
      }
      radius = std::min(radius, 1e16);
      Evaluate(true);
      linearised = true;
    } else {
      Scatter(x);
      if (dogleg) {
        radius *= 0.5;
      } else {
        radius /= decrease;
        decrease *= 2.0;
      }
      if (radius < 1e-32) {
        sum.termination = Summary::Termination::kConvergence;
        why = "trust region too small";
        break;
      }
    }
  }
  sum.final_cost = cost;
  char line[160];
  std::snprintf(line, sizeof line, "Own %s: iterations %d, initial cost %.6e, final cost %.6e, %s",
                dogleg ? "dogleg" : "Levenberg-Marquardt", sum.iterations, sum.initial_cost, sum.final_cost, why);
  sum.message = line;
  return sum;
}

LeastSquaresProblem::Summary LeastSquaresProblem::SolveOwn(const Options& options) {
  OwnMinimiser m(*this, options);
  return m.Run();
}

}  // namespace gaitlift::reconstruct
