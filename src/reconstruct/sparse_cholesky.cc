#include "sparse_cholesky.h"

#include <Eigen/Cholesky>
#include <algorithm>

namespace gaitlift::reconstruct {
namespace {
// Relaxed supernodes: at most this many columns, and zeros at most this
// part of the panel. Measured on the treadmill walk of the speed table
// (900-frame segments; widths 8-64, zeros 10-50 %): 32 columns and 20 %
// took the fewest instructions, 2.6 G against 2.9 G with Eigen's simplicial
// factorisation and 3.6 G with exact supernodes (about 2 columns each).
constexpr int kMaxWidth = 32;
constexpr long long kZeroNumerator = 1, kZeroDenominator = 5;
}  // namespace

void SupernodalCholesky::Analyse(int n, const int* outer, const int* inner, int a, int b) {
  sym_.n = n;
  outer_ = outer;
  inner_ = inner;
  // Rows of the strictly lower part, row by row (A(i, k), k < i).
  std::vector<int> row_outer(n + 1, 0), row_inner;
  for (int k = 0; k < n; ++k) {
    for (int p = outer[k]; p < outer[k + 1]; ++p) {
      if (inner[p] > k) ++row_outer[inner[p] + 1];
    }
  }
  for (int i = 0; i < n; ++i) row_outer[i + 1] += row_outer[i];
  row_inner.resize(row_outer[n]);
  std::vector<int> fill(n, 0);
  for (int k = 0; k < n; ++k) {
    for (int p = outer[k]; p < outer[k + 1]; ++p) {
      const int i = inner[p];
      if (i > k) row_inner[row_outer[i] + fill[i]++] = k;
    }
  }
  // Elimination tree (Liu's algorithm, with path compression).
  std::vector<int> parent(n, -1), ancestor(n, -1);
  for (int i = 0; i < n; ++i) {
    for (int p = row_outer[i]; p < row_outer[i + 1]; ++p) {
      int r = row_inner[p];
      while (ancestor[r] != -1 && ancestor[r] != i) {
        const int t = ancestor[r];
        ancestor[r] = i;
        r = t;
      }
      if (ancestor[r] == -1) {
        ancestor[r] = i;
        parent[r] = i;
      }
    }
  }
  // Column structures of L: A's column and the children's, less the child.
  std::vector<int> child_head(n, -1), child_next(n, -1);
  for (int j = n - 1; j >= 0; --j) {
    if (parent[j] >= 0) {
      child_next[j] = child_head[parent[j]];
      child_head[parent[j]] = j;
    }
  }
  std::vector<int> col_start(n + 1, 0), cols;
  std::vector<int> mark(n, -1);
  cols.reserve(static_cast<size_t>(outer[n]) * 2);
  for (int j = 0; j < n; ++j) {
    const size_t begin = cols.size();
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int i = inner[p];
      if (mark[i] != j) {
        mark[i] = j;
        cols.push_back(i);
      }
    }
    if (mark[j] != j) {
      mark[j] = j;
      cols.push_back(j);
    }
    for (int c = child_head[j]; c != -1; c = child_next[c]) {
      for (int p = col_start[c]; p < col_start[c + 1]; ++p) {
        const int i = cols[p];
        if (i > c && mark[i] != j) {
          mark[i] = j;
          cols.push_back(i);
        }
      }
    }
    std::sort(cols.begin() + static_cast<long>(begin), cols.end());
    col_start[j + 1] = static_cast<int>(cols.size());
  }
  // Two parts only if no column of L in the first reaches the second.
  bool parts = 0 < a && a < b && b <= n;
  for (int j = 0; parts && j < a; ++j) {
    for (int p = col_start[j]; p < col_start[j + 1]; ++p) {
      if (cols[p] >= a && cols[p] < b) {
        parts = false;
        break;
      }
    }
  }
  // Supernodes: runs of columns each the parent of the one before, merged
  // while the zeros they then store stay a small part of the panel
  // (relaxed amalgamation; exact structures here give runs of ~2 columns,
  // too narrow for the dense products to pay).
  auto count = [&](int j) { return col_start[j + 1] - col_start[j]; };
  sym_.first.clear();
  sym_.of_column.assign(n, 0);
  long long true_entries = 0;
  for (int j = 0; j < n; ++j) {
    bool joins = false;
    if (j > 0 && parent[j - 1] == j && !(parts && (j == a || j == b))) {  // Not across a part's end.
      const int f = sym_.first.back(), w = j - f + 1;
      const long long m = (j - f) + count(j);           // Rows: f .. j - 1, then column j's.
      const long long panel = m * w - static_cast<long long>(w) * (w - 1) / 2;  // Its lower trapezoid.
      const long long entries = true_entries + count(j);
      joins = w <= kMaxWidth && (panel - entries) * kZeroDenominator <= panel * kZeroNumerator;
    }
    if (!joins) {
      sym_.first.push_back(j);
      true_entries = 0;
    }
    true_entries += count(j);
    sym_.of_column[j] = static_cast<int>(sym_.first.size()) - 1;
  }
  sym_.first.push_back(n);
  const int ns = num_supernodes();
  sym_.row_start.assign(ns + 1, 0);
  sym_.rows.clear();
  sym_.panel_start.assign(ns + 1, 0);
  for (int s = 0; s < ns; ++s) {
    const int f = sym_.first[s], last = sym_.first[s + 1] - 1;
    for (int c = f; c < last; ++c) sym_.rows.push_back(c);
    sym_.rows.insert(sym_.rows.end(), cols.begin() + col_start[last], cols.begin() + col_start[last + 1]);
    sym_.row_start[s + 1] = static_cast<int>(sym_.rows.size());
    const long long m = sym_.row_start[s + 1] - sym_.row_start[s], w = last + 1 - f;
    sym_.panel_start[s + 1] = sym_.panel_start[s] + m * w;
  }
  sym_.part_end[0] = parts ? sym_.of_column[a] : 0;
  sym_.part_end[1] = parts ? (b < n ? sym_.of_column[b] : ns) : 0;
  sym_.separator = parts ? b : 0;
  sym_.separator_row.assign(ns, 0);
  for (int s = 0; s < sym_.part_end[1]; ++s) {
    const int* rs = sym_.rows.data() + sym_.row_start[s];
    const int m = sym_.row_start[s + 1] - sym_.row_start[s];
    sym_.separator_row[s] = static_cast<int>(std::lower_bound(rs, rs + m, sym_.separator) - rs);
  }
  Prepare();
}

void SupernodalCholesky::Adopt(const Symbolic& sym, const int* outer, const int* inner) {
  sym_ = sym;
  outer_ = outer;
  inner_ = inner;
  Prepare();
}

void SupernodalCholesky::Prepare() {
  const int n = sym_.n, ns = num_supernodes();
  const size_t panel_bytes = (static_cast<size_t>(sym_.panel_start[ns]) * sizeof(double) + 63) / 64 * 64;
  panel_.reset(static_cast<double*>(std::aligned_alloc(64, std::max<size_t>(panel_bytes, 64))));
  for (int part = 0; part < 2; ++part) {
    relative_[part].assign(n, 0);
    head_[part].assign(ns, -1);
    forward_separator_[part].assign(n - sym_.separator, 0.0);
  }
  next_.assign(ns, -1);
  cursor_.assign(ns, 0);
}

bool SupernodalCholesky::FactoriseAndSolve(const double* values, Eigen::VectorXd* b, const RunBoth* both) {
  if (!Factorise(values, b->data(), both)) return false;
  BackwardAll(b->data(), both);
  return true;
}

bool SupernodalCholesky::Factorise(const double* values, double* forward, const RunBoth* both) {
  for (int part = 0; part < 2; ++part) std::fill(head_[part].begin(), head_[part].end(), -1);
  if (has_parts()) {
    bool ok[2] = {true, true};
    const std::function<void()> first = [&] { ok[0] = FactoriseRange(0, sym_.part_end[0], 0, values, forward); };
    const std::function<void()> second = [&] {
      ok[1] = FactoriseRange(sym_.part_end[0], sym_.part_end[1], 1, values, forward);
    };
    if (both != nullptr) {
      (*both)(first, second);
    } else {
      first();
      second();
    }
    if (!ok[0] || !ok[1]) return false;
    if (forward != nullptr) {  // The parts' products for the separator's rows, the first's then the second's.
      for (int part = 0; part < 2; ++part) {
        for (int i = sym_.separator; i < sym_.n; ++i) forward[i] -= forward_separator_[part][i - sym_.separator];
      }
    }
  }
  return FactoriseRange(sym_.part_end[1], num_supernodes(), 2, values, forward);
}

bool SupernodalCholesky::FactoriseRange(int begin, int end, int part, const double* values, double* forward) {
  using Panel = Eigen::Map<Eigen::MatrixXd>;
  const int own = part == 2 ? 0 : part;  // Scratch and the list new updates go to.
  std::vector<int>& relative = relative_[own];
  auto& update = update_[own];
  std::vector<int>& head = head_[own];
  if (forward != nullptr && part < 2) {
    std::fill(forward_separator_[part].begin(), forward_separator_[part].end(), 0.0);
  }
  for (int s = begin; s < end; ++s) {
    const int f = sym_.first[s], l = sym_.first[s + 1], w = l - f;
    const int* rs = sym_.rows.data() + sym_.row_start[s];
    const int m = sym_.row_start[s + 1] - sym_.row_start[s];
    double* p = panel_.get() + sym_.panel_start[s];
    std::fill(p, p + static_cast<long long>(m) * w, 0.0);
    for (int i = 0; i < m; ++i) relative[rs[i]] = i;
    for (int c = 0; c < w; ++c) {
      for (int q = outer_[f + c]; q < outer_[f + c + 1]; ++q) p[relative[inner_[q]] + c * m] = values[q];
    }
    // Updates from the supernodes below whose rows reach these columns (in
    // the separator: the first part's, then the second's, then its own).
    for (int list = 0; list < (part == 2 ? 2 : 1); ++list) {
      std::vector<int>& from = head_[part == 2 ? list : own];
      for (int d = from[s]; d != -1;) {
        const int next = next_[d];
        const int* rd = sym_.rows.data() + sym_.row_start[d];
        const int md = sym_.row_start[d + 1] - sym_.row_start[d], wd = sym_.first[d + 1] - sym_.first[d];
        const int first = cursor_[d];
        int last = first;
        while (last < md && rd[last] < l) ++last;
        const int below = md - first, across = last - first;
        const Panel pd(panel_.get() + sym_.panel_start[d], md, wd);
        update.resize(static_cast<size_t>(below) * across);
        Panel u(update.data(), below, across);
        u.noalias() = pd.block(first, 0, below, wd) * pd.block(first, 0, across, wd).transpose();
        for (int k = 0; k < across; ++k) {
          double* col = p + static_cast<long long>(rd[first + k] - f) * m;
          const double* uk = update.data() + static_cast<long long>(k) * below;
          for (int i = k; i < below; ++i) col[relative[rd[first + i]]] -= uk[i];
        }
        cursor_[d] = last;
        if (last < md) {
          const int t = sym_.of_column[rd[last]];
          next_[d] = head[t];
          head[t] = d;
        }
        d = next;
      }
    }
    Panel ps(p, m, w);
    Eigen::Ref<Eigen::MatrixXd> top = ps.topRows(w);
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(top);
    if (llt.info() != Eigen::Success) return false;
    if (m > w) {
      ps.topRows(w).triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(ps.bottomRows(m - w));
      cursor_[s] = w;
      const int t = sym_.of_column[rs[w]];
      next_[s] = head[t];
      head[t] = s;
    }
    if (forward != nullptr) {
      Forward(s, forward, part < 2 ? forward_separator_[part].data() : nullptr);
    }
  }
  return true;
}

namespace {
// Scratch for the triangular solves, one per thread (the two parts' solves
// run side by side), aligned as every buffer Eigen works on here.
AlignedVector& SolveScratch(int size) {
  thread_local AlignedVector scratch;
  if (static_cast<int>(scratch.size()) < size) scratch.resize(static_cast<size_t>(size));
  return scratch;
}
}  // namespace

void SupernodalCholesky::Forward(int s, double* b, double* separator) const {
  // The panel's triangle, then its rows below by one dense product,
  // scattered (rows from `split` on are the separator's).
  const int f = sym_.first[s], w = sym_.first[s + 1] - f;
  const int* rs = sym_.rows.data() + sym_.row_start[s];
  const int m = sym_.row_start[s + 1] - sym_.row_start[s];
  const int split = separator != nullptr ? std::max(sym_.separator_row[s], w) : m;
  const Eigen::Map<const Eigen::MatrixXd> panel(panel_.get() + sym_.panel_start[s], m, w);
  Eigen::Map<Eigen::VectorXd> top(b + f, w);
  panel.topRows(w).triangularView<Eigen::Lower>().solveInPlace(top);
  if (m == w) return;
  auto& scratch = SolveScratch(m - w);
  Eigen::Map<Eigen::VectorXd> below(scratch.data(), m - w);
  below.noalias() = panel.bottomRows(m - w) * top;
  for (int i = w; i < split; ++i) b[rs[i]] -= below[i - w];
  for (int i = split; i < m; ++i) separator[rs[i] - sym_.separator] += below[i - w];
}

void SupernodalCholesky::ForwardAll(double* b) const {
  std::vector<double> separator[2];
  for (int part = 0; part < 2 && has_parts(); ++part) {
    separator[part].assign(sym_.n - sym_.separator, 0.0);
    for (int s = part == 0 ? 0 : sym_.part_end[0]; s < sym_.part_end[part]; ++s) Forward(s, b, separator[part].data());
  }
  for (int part = 0; part < 2 && has_parts(); ++part) {
    for (int i = sym_.separator; i < sym_.n; ++i) b[i] -= separator[part][i - sym_.separator];
  }
  for (int s = sym_.part_end[1]; s < num_supernodes(); ++s) Forward(s, b, nullptr);
}

void SupernodalCholesky::BackwardAll(double* b, const RunBoth* both) const {
  for (int s = num_supernodes() - 1; s >= sym_.part_end[1]; --s) Backward(s, b);
  if (!has_parts()) return;
  // Each part reads the separator's entries and writes its own.
  const std::function<void()> first = [&] {
    for (int s = sym_.part_end[0] - 1; s >= 0; --s) Backward(s, b);
  };
  const std::function<void()> second = [&] {
    for (int s = sym_.part_end[1] - 1; s >= sym_.part_end[0]; --s) Backward(s, b);
  };
  if (both != nullptr) {
    (*both)(first, second);
  } else {
    first();
    second();
  }
}

void SupernodalCholesky::Backward(int s, double* b) const {
  // The rows below gathered and taken off by one dense product, then the
  // panel's triangle.
  const int f = sym_.first[s], w = sym_.first[s + 1] - f;
  const int* rs = sym_.rows.data() + sym_.row_start[s];
  const int m = sym_.row_start[s + 1] - sym_.row_start[s];
  const Eigen::Map<const Eigen::MatrixXd> panel(panel_.get() + sym_.panel_start[s], m, w);
  Eigen::Map<Eigen::VectorXd> top(b + f, w);
  if (m > w) {
    auto& scratch = SolveScratch(m - w);
    Eigen::Map<Eigen::VectorXd> below(scratch.data(), m - w);
    for (int i = w; i < m; ++i) below[i - w] = b[rs[i]];
    top.noalias() -= panel.bottomRows(m - w).transpose() * below;
  }
  panel.topRows(w).triangularView<Eigen::Lower>().transpose().solveInPlace(top);
}

void SupernodalCholesky::Solve(Eigen::VectorXd* x) const {
  ForwardAll(x->data());
  BackwardAll(x->data(), nullptr);
}

}  // namespace gaitlift::reconstruct
