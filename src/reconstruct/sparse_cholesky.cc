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

void SupernodalCholesky::Analyse(int n, const int* outer, const int* inner) {
  n_ = n;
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
  // Supernodes: runs of columns each the parent of the one before, merged
  // while the zeros they then store stay a small part of the panel
  // (relaxed amalgamation; exact structures here give runs of ~2 columns,
  // too narrow for the dense products to pay).
  auto count = [&](int j) { return col_start[j + 1] - col_start[j]; };
  first_.clear();
  of_column_.assign(n, 0);
  long long true_entries = 0;
  for (int j = 0; j < n; ++j) {
    bool joins = false;
    if (j > 0 && parent[j - 1] == j) {
      const int f = first_.back(), w = j - f + 1;
      const long long m = (j - f) + count(j);           // Rows: f .. j - 1, then column j's.
      const long long panel = m * w - static_cast<long long>(w) * (w - 1) / 2;  // Its lower trapezoid.
      const long long entries = true_entries + count(j);
      joins = w <= kMaxWidth && (panel - entries) * kZeroDenominator <= panel * kZeroNumerator;
    }
    if (!joins) {
      first_.push_back(j);
      true_entries = 0;
    }
    true_entries += count(j);
    of_column_[j] = static_cast<int>(first_.size()) - 1;
  }
  first_.push_back(n);
  const int ns = num_supernodes();
  row_start_.assign(ns + 1, 0);
  rows_.clear();
  panel_start_.assign(ns + 1, 0);
  for (int s = 0; s < ns; ++s) {
    const int f = first_[s], last = first_[s + 1] - 1;
    for (int c = f; c < last; ++c) rows_.push_back(c);
    rows_.insert(rows_.end(), cols.begin() + col_start[last], cols.begin() + col_start[last + 1]);
    row_start_[s + 1] = static_cast<int>(rows_.size());
    const long long m = row_start_[s + 1] - row_start_[s], w = last + 1 - f;
    panel_start_[s + 1] = panel_start_[s] + m * w;
  }
  panel_.reset(new double[static_cast<size_t>(panel_start_[ns])]);
  relative_.assign(n, 0);
  head_.assign(ns, -1);
  next_.assign(ns, -1);
  cursor_.assign(ns, 0);
}

bool SupernodalCholesky::FactoriseAndSolve(const double* values, Eigen::VectorXd* b) {
  if (!Factorise(values, b->data())) return false;
  for (int s = num_supernodes() - 1; s >= 0; --s) Backward(s, b->data());
  return true;
}

bool SupernodalCholesky::Factorise(const double* values, double* forward) {
  using Panel = Eigen::Map<Eigen::MatrixXd>;
  const int ns = num_supernodes();
  std::fill(head_.begin(), head_.end(), -1);
  for (int s = 0; s < ns; ++s) {
    const int f = first_[s], l = first_[s + 1], w = l - f;
    const int* rs = rows_.data() + row_start_[s];
    const int m = row_start_[s + 1] - row_start_[s];
    double* p = panel_.get() + panel_start_[s];
    std::fill(p, p + static_cast<long long>(m) * w, 0.0);
    for (int i = 0; i < m; ++i) relative_[rs[i]] = i;
    for (int c = 0; c < w; ++c) {
      for (int q = outer_[f + c]; q < outer_[f + c + 1]; ++q) p[relative_[inner_[q]] + c * m] = values[q];
    }
    // Updates from the supernodes below whose rows reach these columns.
    for (int d = head_[s]; d != -1;) {
      const int next = next_[d];
      const int* rd = rows_.data() + row_start_[d];
      const int md = row_start_[d + 1] - row_start_[d], wd = first_[d + 1] - first_[d];
      const int begin = cursor_[d];
      int end = begin;
      while (end < md && rd[end] < l) ++end;
      const int below = md - begin, across = end - begin;
      const Panel pd(panel_.get() + panel_start_[d], md, wd);
      update_.resize(static_cast<size_t>(below) * across);
      Panel u(update_.data(), below, across);
      u.noalias() = pd.block(begin, 0, below, wd) * pd.block(begin, 0, across, wd).transpose();
      for (int k = 0; k < across; ++k) {
        double* col = p + static_cast<long long>(rd[begin + k] - f) * m;
        const double* uk = update_.data() + static_cast<long long>(k) * below;
        for (int i = k; i < below; ++i) col[relative_[rd[begin + i]]] -= uk[i];
      }
      cursor_[d] = end;
      if (end < md) {
        const int t = of_column_[rd[end]];
        next_[d] = head_[t];
        head_[t] = d;
      }
      d = next;
    }
    Panel ps(p, m, w);
    Eigen::Ref<Eigen::MatrixXd> top = ps.topRows(w);
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(top);
    if (llt.info() != Eigen::Success) return false;
    if (m > w) {
      ps.topRows(w).triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(ps.bottomRows(m - w));
      cursor_[s] = w;
      const int t = of_column_[rs[w]];
      next_[s] = head_[t];
      head_[t] = s;
    }
    if (forward != nullptr) Forward(s, forward);
  }
  return true;
}

void SupernodalCholesky::Forward(int s, double* b) const {
  const int f = first_[s], w = first_[s + 1] - f;
  const int* rs = rows_.data() + row_start_[s];
  const int m = row_start_[s + 1] - row_start_[s];
  const double* p = panel_.get() + panel_start_[s];
  for (int c = 0; c < w; ++c) {  // Column by column.
    const double* col = p + static_cast<long long>(c) * m;
    const double y = b[f + c] /= col[c];
    for (int i = c + 1; i < m; ++i) b[rs[i]] -= col[i] * y;
  }
}

void SupernodalCholesky::Backward(int s, double* b) const {
  const int f = first_[s], w = first_[s + 1] - f;
  const int* rs = rows_.data() + row_start_[s];
  const int m = row_start_[s + 1] - row_start_[s];
  const double* p = panel_.get() + panel_start_[s];
  for (int c = w - 1; c >= 0; --c) {
    const double* col = p + static_cast<long long>(c) * m;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = c + 1;
    for (; i + 4 <= m; i += 4) {
      s0 += col[i] * b[rs[i]];
      s1 += col[i + 1] * b[rs[i + 1]];
      s2 += col[i + 2] * b[rs[i + 2]];
      s3 += col[i + 3] * b[rs[i + 3]];
    }
    for (; i < m; ++i) s0 += col[i] * b[rs[i]];
    b[f + c] = (b[f + c] - ((s0 + s1) + (s2 + s3))) / col[c];
  }
}

void SupernodalCholesky::Solve(Eigen::VectorXd* x) const {
  const int ns = num_supernodes();
  for (int s = 0; s < ns; ++s) Forward(s, x->data());
  for (int s = ns - 1; s >= 0; --s) Backward(s, x->data());
}

}  // namespace gaitlift::reconstruct
