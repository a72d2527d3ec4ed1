#include "least_squares.h"

#include <suitesparse/amd.h>
#include <suitesparse/camd.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <thread>
#include <utility>

#include "sparse_cholesky.h"

namespace gaitlift::reconstruct {
namespace {
// The factorisation in two parts and a separator (FillReducingOrder): only
// from this many variables, and with the separator at most 1/this of them.
constexpr int kMinPartedVars = 600;
constexpr int kMaxSeparatorShare = 8;
// How long the second thread spins for its next job before it blocks (OwnMinimiser::Work).
constexpr int kSpinPauses = 20000;
// Analyses kept per thread (OwnMinimiser::Kept): a segment's solve builds
// two or three problems of different structures, each met again in the next segment.
constexpr size_t kKeptAnalyses = 3;
// Options::loss_curvature: taken in after a full Gauss-Newton step that
// gained this much more than predicted, with its radial factor held at
// this or more (alpha <= 1/2). On 100k-frame treadmill walks 0.5 took
// fewer iterations than 0.3, 0.7 or 0.9, and 1.05 fewer than 1.15 or 1.25
// (docs/benchmarks.md, "The robust losses' curvature").
constexpr double kCurvatureOnGain = 1.05;
constexpr double kMinRadialCurvature = 0.25;

std::atomic<const ReferenceMinimiser*> g_reference{nullptr};
}  // namespace

LeastSquaresProblem::LeastSquaresProblem() = default;
LeastSquaresProblem::~LeastSquaresProblem() = default;

int LeastSquaresProblem::BlockOf(double* x, int size) {
  const auto [it, added] = index_.emplace(x, static_cast<int>(blocks_.size()));
  if (!added && blocks_[it->second].size != size && misuse_.empty()) {
    misuse_ = "a parameter block registered with " + std::to_string(blocks_[it->second].size) +
              " entries is used again with " + std::to_string(size);
  }
  if (added) {
    if (size > 32 && misuse_.empty()) {  // Entry masks (free entries, DependsOnEntries) are 32 bits.
      misuse_ = "a parameter block of " + std::to_string(size) + " entries (at most 32)";
    }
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
  if (sizes.size() != blocks.size() && misuse_.empty()) {
    misuse_ = "a residual block given " + std::to_string(blocks.size()) + " parameter blocks; its cost declares " +
              std::to_string(sizes.size());
  }
  for (size_t i = 0; i < blocks.size() && i < sizes.size(); ++i) r.blocks.push_back(BlockOf(blocks[i], sizes[i]));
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
  if (!misuse_.empty()) {
    Summary failed;
    failed.termination = Summary::Termination::kFailure;
    failed.message = "LeastSquaresProblem misused: " + misuse_;
    return failed;
  }
  if (options.minimiser == Minimiser::kCeres) {
    const ReferenceMinimiser* reference = g_reference.load();
    if (reference == nullptr) {
      Summary failed;
      failed.termination = Summary::Termination::kFailure;
      failed.message =
          "the reference minimiser (Ceres Solver's) is not installed in this program "
          "(UseReferenceMinimiser(CeresMinimiser()), gaitlift_reconstruct_ceres)";
      return failed;
    }
    return reference->solve(*this, options);
  }
  return SolveOwn(options);
}

void UseReferenceMinimiser(const ReferenceMinimiser* minimiser) { g_reference.store(minimiser); }

bool HasReferenceMinimiser() { return g_reference.load() != nullptr; }

// The minimiser: variables are the free entries of the non-constant blocks.
class OwnMinimiser {
 public:
  using Summary = LeastSquaresProblem::Summary;

  OwnMinimiser(LeastSquaresProblem& p, const LeastSquaresProblem::Options& o) : p_(p), o_(o) {}
  ~OwnMinimiser();

  Summary Run();

 private:
  struct Layout {  // Of one residual block.
    int rows = 0;
    int residual_offset = 0;  // Into r_.
    int local_offset = 0;     // Into st_.vars (its variables, block by block).
    int locals = 0;
    int pair_offset = 0;      // Into st_.pairs (H offsets of its locals' lower triangle).
    int block_offset = 0;     // Into xs_ and jacs_.
  };
  // What Analyse finds for one structure of problem: the variables, the
  // layout of J'J and of each residual's part in it, the two parts, and
  // the factor's structure (after the first factorisation). With
  // reuse_analyses, kept per thread for the next problems of the same
  // structure: a long walk's segments repeat theirs (robust_solver.cc
  // builds them alike), and the analysis is ~15 % of a segment's solve.
  struct Analysis;
  // The structure Analyse reads: per block its size, held entries and the
  // rank of its ordering key; per residual its rows, blocks and the entries
  // it uses; the ordering asked for. Equal signatures, equal analyses.
  std::vector<int64_t> Signature() const;
  static std::vector<std::shared_ptr<Analysis>>& Kept();  // This thread's, the last used first.
  void Analyse();
  void Save(Analysis* a) const;
  void Restore(const Analysis& a);
  // The scratch for the structure, the blocks' values and where each cost
  // writes its Jacobians, and the vectors of the variables' size.
  void Bind();
  // The blocks with free entries in AMD's order of the graph of blocks that
  // share a residual, numbered in `by_key` order (without `minimum_degree`:
  // in that order); then the held blocks. With two parts and a separator
  // when they pay: `parts` gets the blocks in each part, which come first
  // in the order (else 0, 0).
  std::vector<int> FillReducingOrder(const std::vector<int>& by_key, bool minimum_degree,
                                     std::array<int, 2>* parts) const;
  // The cost at the blocks' current values; with `linearise`, also the
  // robustified Jacobian's J'J into h_ and J'r into g_. Infinity when a
  // cost function fails or gives a non-finite value.
  double Evaluate(bool linearise);
  // One part's residuals (their cost into part_cost_[part]); false when a
  // cost function fails or gives a non-finite value.
  bool EvaluatePart(int part, bool linearise);
  // The residuals in two fixed parts, by time (the blocks' ordering keys):
  // each adds its J'J and J'r into H and g, the second part's entries that
  // the first part also adds to into side entries (after H's, after g's),
  // summed in after both. The sums are the same for any number of threads.
  void Partition();
  void Work();  // The second thread's loop.
  // Runs `first` here and `second` on the second thread if there is one
  // and it gets to it first, else here after `first`.
  void RunBoth(const std::function<void()>& first, const std::function<void()>& second);
  void Gather(Eigen::VectorXd* x) const;
  void Scatter(const Eigen::VectorXd& x);
  // Solves (H + mu D^2) step = -g; false when the factorisation fails.
  bool SolveDamped(double mu, Eigen::VectorXd* step);
  // The step, = a gn_ + b cauchy_.
  Eigen::VectorXd Dogleg(double radius, double* a, double* b) const;
  Eigen::VectorXd Multiply(const Eigen::VectorXd& v) const;

  LeastSquaresProblem& p_;
  const LeastSquaresProblem::Options& o_;
  // What Analyse finds (the first variable of each block is kept in the block).
  struct Structure {
    int num_vars = 0;
    std::vector<Layout> layout;
    std::vector<int> vars;            // Per residual, per local column: the variable,
    std::vector<int> source, stride;  // where its column starts in the cost's Jacobians and their row stride.
    std::vector<int> pairs;           // Per residual, per local pair (i >= j): offset into h_'s values.
    int max_rows = 0, max_params = 0, max_locals = 0;
    size_t rows = 0;                    // Of all the residuals.
    std::vector<int> free;              // Free entries per block.
    std::vector<int> h_outer, h_inner;  // J'J's lower triangle, compressed columns (diagonal first: h_[h_outer[c]]).
    // The two parts (Partition): their residuals, where each local column's
    // J'r goes in gbuf_ (g, then the side entries), and the side entries to
    // sum in (into H's values, into g).
    std::vector<int> part[2];
    std::vector<int> g_index;
    std::vector<std::pair<int, int>> h_side, g_side;  // (entry, side entry)
    int part_vars[2] = {0, 0};  // The factorisation's parts end at these variables (SupernodalCholesky::Analyse).
  };
  Structure st_;
  std::vector<double> h_;
  Eigen::VectorXd g_, d2_;   // J'r; the clamped diagonal of J'J (the metric).
  Eigen::VectorXd gn_, cauchy_;  // The dogleg's two steps (in variables).
  double gn_norm_ = 0.0;         // |D gn|: the Gauss-Newton step's length in the metric.
  SupernodalCholesky cholesky_;
  Eigen::VectorXd diag_values_;
  bool analysed_ = false;
  std::shared_ptr<Analysis> analysis_;  // This problem's, as kept.
  // Per residual, per parameter block (from its layout's block_offset): the
  // values, and where the cost writes the block's Jacobian (nullptr when
  // the block is held constant); the cost function reads these directly.
  std::vector<const double*> xs_;
  std::vector<double*> jacs_;
  // Scratch.
  // Aligned (sparse_cholesky.h): Eigen's vector kernels on them must not
  // round by where the heap put them.
  AlignedVector r_, jac_, local_;
  std::vector<double> gbuf_;     // J'r, then the second part's side entries (Structure::g_side).
  AlignedVector jac1_, local1_;  // The second part's scratch.
  double part_cost_[2] = {0, 0};
  bool loss_curvature_ = false;  // J'J takes the losses' negative curvature in (Options::loss_curvature).
  bool part_ok_[2] = {true, true};
  // The second thread, when the options give two. jobs_ counts the jobs
  // asked for (RunBoth's second, job_); open_ is the one still unclaimed (-1:
  // none), taken by whichever thread gets to it first (the worker's
  // wake-up can take longer than the first job); done_ counts the jobs
  // the worker finished.
  // The worker blocks on signal_, raised for each job and, ahead of one,
  // when the factorisation starts (Prewake): it then spins until the job
  // comes, its wake-up hidden behind the factorisation.
  void Prewake();
  std::thread worker_;
  std::atomic<int> jobs_{0}, open_{-1}, done_{0}, signal_{0};
  const std::function<void()>* job_ = nullptr;
  SupernodalCholesky::RunBoth run_both_;  // RunBoth, for the factorisation's two parts.
  std::atomic<bool> stop_{false};
};

std::vector<int> OwnMinimiser::FillReducingOrder(const std::vector<int>& by_key, bool minimum_degree,
                                                 std::array<int, 2>* parts) const {
  const std::vector<LeastSquaresProblem::Block>& blocks = p_.blocks_;
  std::vector<int> node(blocks.size(), -1), block_of;
  for (int b : by_key) {
    if (blocks[b].constant || static_cast<int>(blocks[b].fixed.size()) == blocks[b].size) continue;
    node[b] = static_cast<int>(block_of.size());
    block_of.push_back(b);
  }
  const int n = static_cast<int>(block_of.size());
  std::vector<std::vector<int>> adjacent(n);
  for (const auto& r : p_.residuals_) {
    for (int x : r.blocks) {
      if (node[x] < 0) continue;
      for (int y : r.blocks) {
        if (node[y] >= 0 && y != x) adjacent[node[x]].push_back(node[y]);
      }
    }
  }
  std::vector<int> ap(n + 1, 0), ai;
  for (int i = 0; i < n; ++i) {
    std::sort(adjacent[i].begin(), adjacent[i].end());
    adjacent[i].erase(std::unique(adjacent[i].begin(), adjacent[i].end()), adjacent[i].end());
    ai.insert(ai.end(), adjacent[i].begin(), adjacent[i].end());
    ap[i + 1] = static_cast<int>(ai.size());
  }
  std::vector<int> order;
  std::vector<int> perm(n);
  // Two parts by time and a separator (nested dissection's first level,
  // SupernodalCholesky): the earlier and later halves of the keyed blocks,
  // less those of the earlier half that share a residual with the later,
  // which join the unkeyed blocks in the separator. Only where the
  // separator stays small (not where links a gait cycle apart cross the
  // middle) and the problem is large enough for two threads to pay.
  std::vector<int> part(n, 2);
  const auto free_vars = [&](int i) {
    return blocks[block_of[i]].size - static_cast<int>(blocks[block_of[i]].fixed.size());
  };
  {
    std::vector<double> keys;
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(blocks[block_of[i]].key)) keys.push_back(blocks[block_of[i]].key);
    }
    if (keys.size() >= 2) {
      const auto mid = keys.begin() + static_cast<long>(keys.size() / 2);
      std::nth_element(keys.begin(), mid, keys.end());
      const double split = *mid;
      for (int i = 0; i < n; ++i) {
        const double key = blocks[block_of[i]].key;
        if (std::isfinite(key)) part[i] = key < split ? 0 : 1;
      }
      // The blocks of either half that share a residual with the other
      // half: the side with fewer variables goes to the separator (a
      // heading window of the later half spans frames of the earlier).
      std::vector<unsigned char> boundary(n, 0);
      int boundary_vars[2] = {0, 0};
      for (int i = 0; i < n; ++i) {
        if (part[i] == 2) continue;
        for (int q = ap[i]; q < ap[i + 1]; ++q) {
          if (part[ai[q]] == 1 - part[i]) {
            boundary[i] = 1;
            boundary_vars[part[i]] += free_vars(i);
            break;
          }
        }
      }
      const int side = boundary_vars[1] < boundary_vars[0] ? 1 : 0;
      for (int i = 0; i < n; ++i) {
        if (boundary[i] && part[i] == side) part[i] = 2;
      }
    }
    int vars[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) vars[part[i]] += free_vars(i);
    const int total = vars[0] + vars[1] + vars[2];
    if (total < kMinPartedVars || vars[0] == 0 || vars[1] == 0 || vars[2] * kMaxSeparatorShare > total) {
      std::fill(part.begin(), part.end(), 2);
    }
  }
  const bool parted = std::find(part.begin(), part.end(), 0) != part.end();
  double control[AMD_CONTROL], info[AMD_INFO];
  // AMD postorders its elimination tree, so a block's later neighbours stay
  // close and the factor's supernodes stay wide; CAMD does too, within
  // each constraint set (the parts, then the separator).
  bool ordered = false;
  if (!minimum_degree) {
    // The keys' order in the first part and the separator; the second part
    // from its far end back towards the separator, each block after the
    // earliest of its neighbours (going forwards, a block keyed after the
    // last frame it spans comes after them; going back, after the first),
    // so that no column of the second part reaches the separator but those
    // next to it.
    for (int i = 0; i < n; ++i) perm[i] = i;
    if (parted) {
      std::vector<double> back(n, 0.0);
      for (int i = 0; i < n; ++i) {
        back[i] = blocks[block_of[i]].key;
        for (int q = ap[i]; q < ap[i + 1]; ++q) back[i] = std::min(back[i], blocks[block_of[ai[q]]].key);
      }
      std::stable_sort(perm.begin(), perm.end(), [&](int x, int y) {
        if (part[x] != part[y]) return part[x] < part[y];
        return part[x] == 1 && back[x] > back[y];
      });
    }
    ordered = true;
  } else if (parted) {
    double camd_control[CAMD_CONTROL], camd_info[CAMD_INFO];
    camd_defaults(camd_control);
    ordered = camd_order(n, ap.data(), ai.data(), perm.data(), camd_control, camd_info, part.data()) == CAMD_OK;
  } else if (n > 0) {
    amd_defaults(control);
    ordered = amd_order(n, ap.data(), ai.data(), perm.data(), control, info) == AMD_OK;
  }
  if (ordered) {
    for (int k : perm) order.push_back(block_of[k]);
  } else {
    order = block_of;
  }
  *parts = {0, 0};
  if (parted && ordered) {
    for (int k : perm) {
      if (part[k] < 2) ++(*parts)[part[k]];
    }
  }
  for (int b : by_key) {
    if (node[b] < 0) order.push_back(b);
  }
  return order;
}

struct OwnMinimiser::Analysis {
  std::vector<int64_t> signature;
  Structure structure;
  std::vector<int> first_var;  // Per block.
  bool has_symbolic = false;   // The factor's, from the first factorisation.
  SupernodalCholesky::Symbolic symbolic;
};

std::vector<std::shared_ptr<OwnMinimiser::Analysis>>& OwnMinimiser::Kept() {
  thread_local std::vector<std::shared_ptr<Analysis>> kept;
  return kept;
}

std::vector<int64_t> OwnMinimiser::Signature() const {
  const std::vector<LeastSquaresProblem::Block>& blocks = p_.blocks_;
  const int nblocks = static_cast<int>(blocks.size());
  // The keys enter Analyse only through comparisons with each other (and
  // whether they are finite): their ranks, ties equal, stand for them.
  std::vector<int> order(nblocks);
  for (int i = 0; i < nblocks; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return blocks[a].key < blocks[b].key; });
  std::vector<int> rank(nblocks);
  int r = 0;
  for (int i = 0; i < nblocks; ++i) {
    const double key = blocks[order[i]].key;
    if (i > 0 && key != blocks[order[i - 1]].key) ++r;
    rank[order[i]] = std::isfinite(key) ? r : -1;
  }
  std::vector<int64_t> sig;
  sig.reserve(2 + 3 * static_cast<size_t>(nblocks) + 8 * p_.residuals_.size());
  sig.push_back(static_cast<int64_t>(o_.ordering));
  sig.push_back(nblocks);
  for (int i = 0; i < nblocks; ++i) {
    int64_t held = 0;
    for (int e : blocks[i].fixed) held |= int64_t{1} << e;
    sig.push_back(blocks[i].size * 2 + (blocks[i].constant ? 1 : 0));
    sig.push_back(held);
    sig.push_back(rank[i]);
  }
  for (const LeastSquaresProblem::Residual& res : p_.residuals_) {
    const auto* depends = dynamic_cast<const DependsOnEntries*>(res.cost.get());
    sig.push_back(-1 - static_cast<int64_t>(res.cost->num_residuals()));  // Negative: where a residual starts.
    for (size_t k = 0; k < res.blocks.size(); ++k) {
      sig.push_back(res.blocks[k]);
      sig.push_back(depends != nullptr ? static_cast<int64_t>(depends->UsedEntries(static_cast<int>(k))) : -1);
    }
  }
  return sig;
}

void OwnMinimiser::Save(Analysis* a) const {
  a->structure = st_;
  a->first_var.resize(p_.blocks_.size());
  for (size_t i = 0; i < p_.blocks_.size(); ++i) a->first_var[i] = p_.blocks_[i].first_var;
}

void OwnMinimiser::Restore(const Analysis& a) {
  st_ = a.structure;
  for (size_t i = 0; i < p_.blocks_.size(); ++i) p_.blocks_[i].first_var = a.first_var[i];
}

void OwnMinimiser::Analyse() {
  std::vector<LeastSquaresProblem::Block>& blocks = p_.blocks_;
  const int nblocks = static_cast<int>(blocks.size());
  std::vector<int> order(nblocks);
  for (int i = 0; i < nblocks; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return blocks[a].key < blocks[b].key; });
  std::array<int, 2> parts{0, 0};
  order = FillReducingOrder(order, o_.ordering == LeastSquaresProblem::Ordering::kMinimumDegree, &parts);
  st_.free.assign(nblocks, 0);
  for (int i : order) {
    LeastSquaresProblem::Block& b = blocks[i];
    b.first_var = -1;
    if (b.constant || static_cast<int>(b.fixed.size()) == b.size) continue;
    b.first_var = st_.num_vars;
    st_.free[i] = b.size - static_cast<int>(b.fixed.size());
    st_.num_vars += st_.free[i];
  }
  // The order's first parts[0] blocks, then parts[1], are the factorisation's parts.
  st_.part_vars[0] = st_.part_vars[1] = 0;
  if (parts[0] > 0 && parts[1] > 0) {
    st_.part_vars[0] = blocks[order[parts[0]]].first_var;
    st_.part_vars[1] = parts[0] + parts[1] < nblocks && blocks[order[parts[0] + parts[1]]].first_var >= 0
                           ? blocks[order[parts[0] + parts[1]]].first_var
                           : st_.num_vars;
  }
  // Per block: its first variable, and which of its entries are free.
  std::vector<int> first(nblocks);
  std::vector<uint32_t> free_mask(nblocks, 0);
  for (int i = 0; i < nblocks; ++i) {
    first[i] = blocks[i].first_var;
    for (int e = 0; e < blocks[i].size; ++e) {
      if (!std::binary_search(blocks[i].fixed.begin(), blocks[i].fixed.end(), e)) free_mask[i] |= 1u << e;
    }
  }
  auto fv = [&](int bi) { return first[bi]; };
  // J'J's lower triangle, block by block: per block B, the later blocks
  // that share a residual with it (compressed: later[after[B] ..]).
  st_.layout.resize(p_.residuals_.size());
  std::vector<int> after(nblocks + 1, 0), later;
  int rows = 0;
  size_t num_locals = 0, num_pairs = 0;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> fill;
    if (pass == 1) {
      for (int bi = 0; bi < nblocks; ++bi) after[bi + 1] += after[bi];
      later.resize(after[nblocks]);
      fill.assign(after.begin(), after.end() - 1);
    }
    for (size_t i = 0; i < p_.residuals_.size(); ++i) {
      const std::vector<int>& rb = p_.residuals_[i].blocks;
      for (int x : rb) {
        if (fv(x) < 0) continue;
        for (int y : rb) {
          if (fv(y) < 0 || fv(x) <= fv(y)) continue;
          if (pass == 0) ++after[y + 1];
          else later[fill[y]++] = x;
        }
      }
      if (pass == 1) continue;
      Layout& l = st_.layout[i];
      l.rows = p_.residuals_[i].cost->num_residuals();
      l.residual_offset = rows;
      rows += l.rows;
      int params = 0;
      size_t locals = 0;  // At most: the cost may use fewer entries (DependsOnEntries).
      for (int bi : rb) {
        params += blocks[bi].size;
        locals += static_cast<size_t>(st_.free[bi]);
      }
      num_locals += locals;
      num_pairs += locals * (locals + 1) / 2;
      st_.max_rows = std::max(st_.max_rows, l.rows);
      st_.max_params = std::max(st_.max_params, params);
      st_.max_locals = std::max(st_.max_locals, static_cast<int>(locals));
    }
  }
  st_.rows = static_cast<size_t>(rows);
  // Each block's later blocks in variable order, once; run[k] is where
  // later[k]'s rows start below the block's own in each of its columns.
  std::vector<int> begin(nblocks), end(nblocks), run(later.size()), below(nblocks, 0);
  for (int bi = 0; bi < nblocks; ++bi) {
    begin[bi] = after[bi];
    std::sort(later.begin() + after[bi], later.begin() + after[bi + 1],
              [&](int x, int y) { return fv(x) < fv(y); });
    end[bi] = static_cast<int>(std::unique(later.begin() + after[bi], later.begin() + after[bi + 1]) - later.begin());
    for (int k = begin[bi]; k < end[bi]; ++k) {
      run[k] = below[bi];
      below[bi] += st_.free[later[k]];
    }
  }
  // Column c of block B: B's rows from c on, then the later blocks' rows.
  st_.h_outer.assign(st_.num_vars + 1, 0);
  for (int bi = 0; bi < nblocks; ++bi) {
    for (int c = 0; c < st_.free[bi]; ++c) st_.h_outer[fv(bi) + c + 1] = (st_.free[bi] - c) + below[bi];
  }
  for (int c = 0; c < st_.num_vars; ++c) st_.h_outer[c + 1] += st_.h_outer[c];
  st_.h_inner.resize(st_.h_outer[st_.num_vars]);
  for (int bi = 0; bi < nblocks; ++bi) {
    const int first = fv(bi);
    for (int c = 0; c < st_.free[bi]; ++c) {
      int o = st_.h_outer[first + c];
      for (int r = first + c; r < first + st_.free[bi]; ++r) st_.h_inner[o++] = r;
      for (int k = begin[bi]; k < end[bi]; ++k) {
        for (int r = 0; r < st_.free[later[k]]; ++r) st_.h_inner[o++] = fv(later[k]) + r;
      }
    }
  }
  const int* out = st_.h_outer.data();
  // Each residual's local columns (its free entries, block by block) and
  // the offsets of their pairs in H.
  st_.vars.reserve(num_locals);
  st_.pairs.reserve(num_pairs);
  st_.source.reserve(num_locals);
  st_.stride.reserve(num_locals);
  std::vector<int> local_block, local_index, rb;
  std::vector<int> column_start, below_own;
  std::vector<int> start;  // Per pair of the residual's blocks (row block, column block): where the row block's run starts.
  for (size_t i = 0; i < p_.residuals_.size(); ++i) {
    const LeastSquaresProblem::Residual& res = p_.residuals_[i];
    Layout& l = st_.layout[i];
    l.local_offset = static_cast<int>(st_.vars.size());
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
        if (!(free_mask[bi] >> e & 1u)) continue;
        if (used >> e & 1u) {
          st_.vars.push_back(b.first_var + free_index);
          local_block.push_back(which);
          local_index.push_back(free_index);
          st_.source.push_back(base + e);
          st_.stride.push_back(b.size);
        }
        ++free_index;
      }
    }
    const int nb = static_cast<int>(rb.size());
    start.assign(static_cast<size_t>(nb) * nb, 0);
    for (int x = 0; x < nb; ++x) {  // Row block x below column block y.
      for (int y = 0; y < nb; ++y) {
        if (fv(rb[x]) <= fv(rb[y])) continue;
        const auto it = std::lower_bound(later.begin() + begin[rb[y]], later.begin() + end[rb[y]], rb[x],
                                         [&](int u, int w) { return fv(u) < fv(w); });
        start[x * nb + y] = run[static_cast<size_t>(it - later.begin())];
      }
    }
    l.locals = static_cast<int>(st_.vars.size()) - l.local_offset;
    l.pair_offset = static_cast<int>(st_.pairs.size());
    const int* v = st_.vars.data() + l.local_offset;
    // Per local column: where its column of H starts, and (for rows of other
    // blocks) where those rows start in it, after its own block's.
    column_start.resize(l.locals);
    below_own.resize(l.locals);
    for (int c = 0; c < l.locals; ++c) {
      column_start[c] = out[v[c]];
      below_own[c] = out[v[c]] + fv(rb[local_block[c]]) + st_.free[rb[local_block[c]]] - v[c];
    }
    st_.pairs.resize(st_.pairs.size() + static_cast<size_t>(l.locals) * (l.locals + 1) / 2);
    int* pair = st_.pairs.data() + l.pair_offset;
    for (int a = 0; a < l.locals; ++a) {
      for (int c = 0; c <= a; ++c) {
        int row = a, col = c;  // Row variable >= column variable.
        if (v[row] < v[col]) std::swap(row, col);
        const int x = local_block[row], y = local_block[col];
        *pair++ = x == y ? column_start[col] + (v[row] - v[col])
                         : below_own[col] + start[x * nb + y] + local_index[row];
      }
    }
  }
  Partition();
}

void OwnMinimiser::Bind() {
  const std::vector<LeastSquaresProblem::Block>& blocks = p_.blocks_;
  r_.assign(st_.rows, 0.0);
  h_.assign(st_.h_inner.size() + st_.h_side.size(), 0.0);
  gbuf_.assign(st_.num_vars + st_.g_side.size(), 0.0);
  jac_.assign(static_cast<size_t>(st_.max_rows) * st_.max_params, 0.0);
  local_.assign(static_cast<size_t>(st_.max_rows) * st_.max_locals, 0.0);
  jac1_ = jac_;
  local1_ = local_;
  xs_.clear();
  jacs_.clear();
  for (int part = 0; part < 2; ++part) {
    double* jac = part == 0 ? jac_.data() : jac1_.data();
    for (int i : st_.part[part]) {
      Layout& l = st_.layout[i];
      l.block_offset = static_cast<int>(xs_.size());
      int col = 0;
      for (int bi : p_.residuals_[i].blocks) {
        const LeastSquaresProblem::Block& b = blocks[bi];
        xs_.push_back(b.x);
        jacs_.push_back(b.first_var >= 0 ? jac + static_cast<size_t>(col) * l.rows : nullptr);
        col += b.size;
      }
    }
  }
  g_.setZero(st_.num_vars);
  d2_.setZero(st_.num_vars);
  diag_values_.resize(st_.num_vars);
}

void OwnMinimiser::Partition() {
  const std::vector<LeastSquaresProblem::Block>& blocks = p_.blocks_;
  const size_t nres = p_.residuals_.size();
  // A residual's time: the earliest key of its blocks (none: after all).
  std::vector<double> key(nres, std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < nres; ++i) {
    for (int bi : p_.residuals_[i].blocks) key[i] = std::min(key[i], blocks[bi].key);
  }
  std::vector<double> keys = key;
  const auto mid = keys.begin() + static_cast<long>(nres / 2);
  double split = std::numeric_limits<double>::infinity();
  if (nres > 0) {
    std::nth_element(keys.begin(), mid, keys.end());
    split = *mid;
  }
  st_.part[0].clear();
  st_.part[1].clear();
  for (size_t i = 0; i < nres; ++i) st_.part[key[i] < split ? 0 : 1].push_back(static_cast<int>(i));
  // Entries the first part adds to; the second part's adds to them go to side entries.
  const int nh = static_cast<int>(st_.h_inner.size());
  std::vector<unsigned char> first_h(nh, 0), first_g(st_.num_vars, 0);
  for (int i : st_.part[0]) {
    const Layout& l = st_.layout[i];
    for (int k = 0; k < l.locals * (l.locals + 1) / 2; ++k) first_h[st_.pairs[l.pair_offset + k]] = 1;
    for (int c = 0; c < l.locals; ++c) first_g[st_.vars[l.local_offset + c]] = 1;
  }
  st_.g_index = st_.vars;
  std::vector<int> side_h(nh, -1), side_g(st_.num_vars, -1);
  st_.h_side.clear();
  st_.g_side.clear();
  for (int i : st_.part[1]) {
    const Layout& l = st_.layout[i];
    for (int k = 0; k < l.locals * (l.locals + 1) / 2; ++k) {
      int& e = st_.pairs[l.pair_offset + k];
      if (!first_h[e]) continue;
      if (side_h[e] < 0) {
        side_h[e] = nh + static_cast<int>(st_.h_side.size());
        st_.h_side.emplace_back(e, side_h[e]);
      }
      e = side_h[e];
    }
    for (int c = 0; c < l.locals; ++c) {
      const int v = st_.vars[l.local_offset + c];
      if (!first_g[v]) continue;
      if (side_g[v] < 0) {
        side_g[v] = st_.num_vars + static_cast<int>(st_.g_side.size());
        st_.g_side.emplace_back(v, side_g[v]);
      }
      st_.g_index[l.local_offset + c] = side_g[v];
    }
  }
}

OwnMinimiser::~OwnMinimiser() {
  if (worker_.joinable()) {
    stop_.store(true);
    signal_.fetch_add(1);
    signal_.notify_one();
    worker_.join();
  }
}

void OwnMinimiser::RunBoth(const std::function<void()>& first, const std::function<void()>& second) {
  if (!worker_.joinable()) {
    first();
    second();
    return;
  }
  job_ = &second;
  const int done = done_.load();
  const int job = jobs_.load() + 1;
  open_.store(job);
  jobs_.store(job);
  signal_.fetch_add(1);
  signal_.notify_one();
  first();
  int expected = job;
  if (open_.compare_exchange_strong(expected, -1)) {
    second();
  } else {
    done_.wait(done);
  }
}

void OwnMinimiser::Prewake() {
  if (!worker_.joinable()) return;
  signal_.fetch_add(1);
  signal_.notify_one();
}

void OwnMinimiser::Work() {
  int seen = 0, signalled = 0;
  while (!stop_) {
    signal_.wait(signalled);
    signalled = signal_.load();
    // Spin for the job (the rest of a factorisation, or the next evaluation
    // right after this one), then block again: ~0.5 ms of pauses. 200,000
    // (a few ms) made the whole reconstruct of the bench's loops and turns
    // 5-8 % slower in wall time on this 2-core machine (the same binary
    // either way, best of 4-10 interleaved runs; docs/benchmarks.md, "Start,
    // and a thread that spun"): a core spinning idle costs the one doing the
    // serial work.
    for (int spin = 0; spin < kSpinPauses && !stop_; ++spin) {
      const int job = jobs_.load();
      if (job == seen) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
        continue;
      }
      seen = job;
      int expected = job;
      if (open_.compare_exchange_strong(expected, -1)) {  // Else the first part's thread took it.
        (*job_)();
        done_.fetch_add(1);
        done_.notify_one();
      }
      spin = 0;
    }
  }
}

// y = H v from the lower triangle.
Eigen::VectorXd OwnMinimiser::Multiply(const Eigen::VectorXd& v) const {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(st_.num_vars);
  const int* out = st_.h_outer.data();
  const int* in = st_.h_inner.data();
  const double* h = h_.data();
  for (int c = 0; c < st_.num_vars; ++c) {
    double yc = h[out[c]] * v[c];
    const double vc = v[c];
    for (int p = out[c] + 1; p < out[c + 1]; ++p) {
      y[in[p]] += h[p] * vc;
      yc += h[p] * v[in[p]];
    }
    y[c] += yc;
  }
  return y;
}

void OwnMinimiser::Gather(Eigen::VectorXd* x) const {
  x->resize(st_.num_vars);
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
// not known at compile time, which is slower). Four dot products at a time:
// one alone is a chain of dependent multiply-adds, four are independent.
template <int kRows>
void AddNormal(const double* J, const double* r, int n, const int* vars, const int* pairs, double* h, double* g,
               int m = kRows) {
  const int rows = kRows > 0 ? kRows : m;
  for (int a = 0; a < n; ++a) {
    const double* ja = J + a * rows;
    double ga = 0.0;
    for (int row = 0; row < rows; ++row) ga += ja[row] * r[row];
    g[vars[a]] += ga;
    int b = 0;
    for (; b + 3 <= a; b += 4) {
      const double* jb = J + b * rows;
      double d0 = 0.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
      for (int row = 0; row < rows; ++row) {
        const double x = ja[row];
        d0 += x * jb[row];
        d1 += x * jb[rows + row];
        d2 += x * jb[2 * rows + row];
        d3 += x * jb[3 * rows + row];
      }
      h[pairs[0]] += d0;
      h[pairs[1]] += d1;
      h[pairs[2]] += d2;
      h[pairs[3]] += d3;
      pairs += 4;
    }
    for (; b <= a; ++b) {
      const double* jb = J + b * rows;
      double dot = 0.0;
      for (int row = 0; row < rows; ++row) dot += ja[row] * jb[row];
      h[*pairs++] += dot;
    }
  }
}

double OwnMinimiser::Evaluate(bool linearise) {
  if (linearise) {
    std::fill(h_.begin(), h_.end(), 0.0);
    std::fill(gbuf_.begin(), gbuf_.end(), 0.0);
  }
  RunBoth([&] { part_ok_[0] = EvaluatePart(0, linearise); }, [&] { part_ok_[1] = EvaluatePart(1, linearise); });
  if (!part_ok_[0] || !part_ok_[1]) return std::numeric_limits<double>::infinity();
  const double cost = part_cost_[0] + part_cost_[1];
  if (linearise) {
    for (const auto& [e, side] : st_.h_side) h_[e] += h_[side];
    for (const auto& [v, side] : st_.g_side) gbuf_[v] += gbuf_[side];
    for (int v = 0; v < st_.num_vars; ++v) g_[v] = gbuf_[v];
    for (int v = 0; v < st_.num_vars; ++v) d2_[v] = std::clamp(h_[st_.h_outer[v]], 1e-6, 1e32);
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

bool OwnMinimiser::EvaluatePart(int part, bool linearise) {
  double cost = 0.0;
  double* h = h_.data();
  double* g = gbuf_.data();
  double* J = part == 0 ? local_.data() : local1_.data();
  const double* jac = part == 0 ? jac_.data() : jac1_.data();
  part_cost_[part] = 0.0;
  for (int i : st_.part[part]) {
    const LeastSquaresProblem::Residual& res = p_.residuals_[i];
    const Layout& l = st_.layout[i];
    double* r = r_.data() + l.residual_offset;
    const bool want = linearise && l.locals > 0;
    if (!res.cost->Evaluate(xs_.data() + l.block_offset, r, want ? jacs_.data() + l.block_offset : nullptr)) {
      return false;
    }
    double s = 0.0;
    for (int k = 0; k < l.rows; ++k) s += r[k] * r[k];
    double rho[3] = {s, 1.0, 0.0};
    if (res.loss != nullptr) res.loss->Evaluate(s, rho);
    if (!std::isfinite(rho[0])) return false;
    cost += 0.5 * rho[0];
    if (!want) continue;
    // The robust loss as a rescaled residual and Jacobian (Triggs et al.,
    // Bundle Adjustment - A Modern Synthesis, 2000, sec. 4.3; Ceres's form).
    // Where the loss's curvature is negative (rho'' < 0) J'J leaves it out,
    // as Ceres does, unless loss_curvature_ takes it in: the radial factor
    // 1 + 2 s rho'' / rho' = (1 - alpha)^2, held at kMinRadialCurvature
    // or more.
    double scale = 1.0, alpha_sq = 0.0;
    if (res.loss != nullptr) {
      scale = std::sqrt(std::max(rho[1], 0.0));
      if (s > 0.0 && rho[1] > 0.0 && (rho[2] > 0.0 || (rho[2] < 0.0 && loss_curvature_))) {
        const double radial = std::max(1.0 + 2.0 * s * rho[2] / rho[1], kMinRadialCurvature);
        const double alpha = 1.0 - std::sqrt(radial);
        alpha_sq = alpha / s;
      }
    }
    // Local dense Jacobian, rows x locals, column-major.
    const int m = l.rows, n = l.locals;
    const int* src = st_.source.data() + l.local_offset;
    const int* stride = st_.stride.data() + l.local_offset;
    for (int c = 0; c < n; ++c) {
      const double* jc = jac + src[c];
      for (int row = 0; row < m; ++row) J[c * m + row] = jc[row * stride[c]];
    }
    // A residual without slope here adds nothing to J'J or J'r (a link
    // weighted 0: robust_solver.cc's stance slip off stance).
    bool flat = true;
    for (int k = 0; k < m * n && flat; ++k) flat = J[k] == 0.0;
    if (flat) continue;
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
    const int* vars = st_.g_index.data() + l.local_offset;
    const int* pairs = st_.pairs.data() + l.pair_offset;
    switch (m) {  // The solver's residual blocks have 1, 2, 5, 6 or 10 rows.
      case 1:
        AddNormal<1>(J, r, n, vars, pairs, h, g);
        break;
      case 2:
        AddNormal<2>(J, r, n, vars, pairs, h, g);
        break;
      case 5:
        AddNormal<5>(J, r, n, vars, pairs, h, g);
        break;
      case 6:
        AddNormal<6>(J, r, n, vars, pairs, h, g);
        break;
      case 10:
        AddNormal<10>(J, r, n, vars, pairs, h, g);
        break;
      default:
        AddNormal<0>(J, r, n, vars, pairs, h, g, m);
        break;
    }
  }
  part_cost_[part] = cost;
  return true;
}

bool OwnMinimiser::SolveDamped(double mu, Eigen::VectorXd* step) {
  Prewake();  // An evaluation follows the factorisation.
  // Damped in place; the diagonal is restored after.
  double* v = h_.data();
  for (int c = 0; c < st_.num_vars; ++c) {
    diag_values_[c] = v[st_.h_outer[c]];
    v[st_.h_outer[c]] += mu * d2_[c];
  }
  if (!analysed_) {
    if (analysis_ && analysis_->has_symbolic) {
      cholesky_.Adopt(analysis_->symbolic, st_.h_outer.data(), st_.h_inner.data());
    } else {
      cholesky_.Analyse(st_.num_vars, st_.h_outer.data(), st_.h_inner.data(), st_.part_vars[0], st_.part_vars[1]);
      if (analysis_) {
        analysis_->symbolic = cholesky_.symbolic();
        analysis_->has_symbolic = true;
      }
    }
    analysed_ = true;
  }
  *step = -g_;
  const bool ok = cholesky_.FactoriseAndSolve(v, step, worker_.joinable() ? &run_both_ : nullptr);
  for (int c = 0; c < st_.num_vars; ++c) v[st_.h_outer[c]] = diag_values_[c];
  return ok && step->allFinite();
}

// Powell's dogleg in the metric D = sqrt(diag(J'J)): the Gauss-Newton step
// when it lies inside the trust region, else the steepest-descent (Cauchy)
// step cut to the region, else the point where the path between them
// leaves it.
Eigen::VectorXd OwnMinimiser::Dogleg(double radius, double* a, double* b) const {
  *a = 1.0;
  *b = 0.0;
  if (gn_norm_ <= radius) return gn_;
  const Eigen::VectorXd d = d2_.cwiseSqrt();
  const double c_norm = (d.cwiseProduct(cauchy_)).norm();
  *a = 0.0;
  *b = radius / c_norm;
  if (c_norm >= radius) return cauchy_ * *b;
  // |D (c + t (gn - c))| = radius, t in [0, 1].
  const Eigen::VectorXd u = d.cwiseProduct(cauchy_), w = d.cwiseProduct(gn_ - cauchy_);
  const double ww = w.squaredNorm(), uw = u.dot(w), uu = u.squaredNorm();
  const double t = (-uw + std::sqrt(std::max(0.0, uw * uw - ww * (uu - radius * radius)))) / ww;
  *a = t;
  *b = 1.0 - t;
  return cauchy_ + t * (gn_ - cauchy_);
}

OwnMinimiser::Summary OwnMinimiser::Run() {
  Summary sum;
  if (!o_.reuse_analyses) {
    Analyse();
  } else {
    std::vector<int64_t> signature = Signature();
    std::vector<std::shared_ptr<Analysis>>& kept = Kept();
    const auto same = std::find_if(kept.begin(), kept.end(),
                                   [&](const std::shared_ptr<Analysis>& a) { return a->signature == signature; });
    if (same != kept.end()) {
      std::rotate(kept.begin(), same, same + 1);
      analysis_ = kept.front();
      Restore(*analysis_);
      sum.analysis_reused = true;
    } else {
      Analyse();
      analysis_ = std::make_shared<Analysis>();
      analysis_->signature = std::move(signature);
      Save(analysis_.get());
      kept.insert(kept.begin(), analysis_);
      if (kept.size() > kKeptAnalyses) kept.pop_back();
    }
  }
  Bind();
  if (o_.threads > 1 && !st_.part[1].empty()) {
    worker_ = std::thread([this] { Work(); });
    run_both_ = [this](const std::function<void()>& first, const std::function<void()>& second) {
      RunBoth(first, second);
    };
  }
  double cost = Evaluate(true);
  sum.initial_cost = sum.final_cost = cost;
  if (!std::isfinite(cost)) {
    sum.message = "the initial point's cost is not finite";
    return sum;
  }
  if (st_.num_vars == 0) {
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
  double g_gn = 0, g_c = 0, h_gg = 0, h_gc = 0, h_cc = 0;  // g'gn, g'c, gn'H gn, gn'H c, c'H c.
  bool have_cauchy = false;  // The Cauchy step and its terms are for the current point.
  double predicted = 0;  // The model's decrease for the step.
  bool newton_step = false;  // The dogleg's step is the full Gauss-Newton step.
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
        // The model's curvature along the Gauss-Newton step, from
        // (H + mu D^2) gn = -g: no product with H.
        g_gn = g_.dot(gn_);
        h_gg = -g_gn - mu * gn_.dot(d2_.cwiseProduct(gn_));
        gn_norm_ = d2_.cwiseSqrt().cwiseProduct(gn_).norm();
        g_c = h_gc = h_cc = 0.0;
        have_cauchy = false;
        linearised = false;
      }
      if (!have_cauchy && gn_norm_ > radius) {
        // Steepest descent in the metric: -alpha D^-2 g, alpha minimising the
        // model; needed only when the Gauss-Newton step leaves the region.
        const Eigen::VectorXd v = g_.cwiseQuotient(d2_);
        const double vhv = v.dot(Multiply(v));
        const double alpha = g_.dot(v) / std::max(vhv, 1e-300);
        cauchy_ = -alpha * v;
        g_c = g_.dot(cauchy_);
        h_gc = -g_c - mu * d2_.cwiseProduct(gn_).dot(cauchy_);
        h_cc = alpha * alpha * vhv;
        have_cauchy = true;
      }
      double a = 0, b = 0;
      step = Dogleg(radius, &a, &b);
      newton_step = a == 1.0 && b == 0.0;
      predicted = -(a * g_gn + b * g_c + 0.5 * (a * a * h_gg + 2.0 * a * b * h_gc + b * b * h_cc));
    } else if (SolveDamped(1.0 / radius, &step)) {
      // s'Hs = -g's - mu s'D^2 s, from (H + mu D^2) s = -g.
      const double gs = g_.dot(step);
      predicted = -(0.5 * gs - 0.5 / radius * step.dot(d2_.cwiseProduct(step)));
    } else {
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
    if (std::isfinite(new_cost) && dogleg && newton_step && quality >= 0.75 && o_.newton_tolerance > 0.0 &&
        change <= o_.newton_tolerance * cost) {
      cost = new_cost;
      sum.termination = Summary::Termination::kConvergence;
      why = "Newton tolerance";
      break;
    }
    if (std::isfinite(new_cost) && quality > 1e-3) {  // Accepted.
      if (dogleg && o_.loss_curvature) {
        if (newton_step && quality > kCurvatureOnGain)
          loss_curvature_ = true;
        else if (quality < 0.75)
          loss_curvature_ = false;
      }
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
      if (loss_curvature_) {  // The step of the corrected model failed: back to the plain one here.
        loss_curvature_ = false;
        Evaluate(true);
        linearised = true;
      }
      if (dogleg) {
        // Half the rejected step's length (Nocedal & Wright, Numerical
        // Optimization, 2nd ed., Alg. 4.1): halving a radius larger than
        // the step would try the same Gauss-Newton step again.
        radius = 0.5 * std::min(radius, d2_.cwiseSqrt().cwiseProduct(step).norm());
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
  char line[224];
  std::snprintf(line, sizeof line, "Own %s: iterations %d, initial cost %.6e, final cost %.6e, factor %lld entries, %s",
                dogleg ? "dogleg" : "Levenberg-Marquardt", sum.iterations, sum.initial_cost, sum.final_cost,
                cholesky_.nonzeros(), why);
  sum.message = line;
  return sum;
}

LeastSquaresProblem::Summary LeastSquaresProblem::SolveOwn(const Options& options) {
  OwnMinimiser m(*this, options);
  return m.Run();
}

}  // namespace gaitlift::reconstruct
