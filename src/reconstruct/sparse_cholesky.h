// A supernodal sparse Cholesky factorisation for the minimiser's normal
// equations; private to the module.
//
// Columns of L with the same structure below them (a parameter block's,
// often a whole frame's) are kept together as one dense panel, and the
// factorisation works panel by panel with dense products (left-looking, as
// in Ng & Peyton, Block sparse Cholesky algorithms on advanced uniprocessor
// computers, SIAM J. Sci. Comput. 14, 1993). The matrix comes in the order
// it is to be factorised in (the minimiser orders its variables by time).
//
// It may come in two parts and a separator: columns [0, a) and [a, b)
// share no entry, and the rest follow (nested dissection's first level).
// Then neither part's columns of L reach the other's, the two are
// factorised (and their triangular solves done) independently, side by
// side when the caller has a second thread, and the separator after them.
// The arithmetic is the same either way.
#pragma once

#include <Eigen/Core>
#include <cstdlib>
#include <functional>
#include <memory>
#include <vector>

namespace gaitlift::reconstruct {

// Doubles on Eigen's aligned allocator: every buffer Eigen's vector kernels
// work on in the minimiser and the factorisation (see panel_ below).
using AlignedVector = std::vector<double, Eigen::aligned_allocator<double>>;

class SupernodalCholesky {
 public:
  // Runs two independent jobs, the second on another thread when there is
  // one, and returns when both are done.
  using RunBoth = std::function<void(const std::function<void()>&, const std::function<void()>&)>;

  // The pattern of A's lower triangle, compressed columns: column j holds
  // rows >= j in increasing order, the diagonal first. With 0 < a < b <= n,
  // columns [0, a) and [a, b) are two parts that share no entry (checked:
  // if they do, the matrix is taken as one).
  void Analyse(int n, const int* outer, const int* inner, int a = 0, int b = 0);
  // L L' = A for values on that pattern; false when A is not positive
  // definite. `both` (may be null) runs the two parts.
  bool Factorise(const double* values, const RunBoth* both = nullptr) { return Factorise(values, nullptr, both); }
  // x = A^-1 b, in place.
  void Solve(Eigen::VectorXd* b) const;
  // Both at once, b = A^-1 b in place (b is left undefined when false): L y = b
  // is solved panel by panel as each is factorised, while the panel is still
  // in cache, instead of in a second pass over all of L. The same arithmetic
  // in the same order as Factorise then Solve.
  bool FactoriseAndSolve(const double* values, Eigen::VectorXd* b, const RunBoth* both = nullptr);

  // The structure Analyse finds (the supernodes, L's rows, the parts): an
  // identical pattern needs no second analysis (the minimiser keeps these
  // for the problems it sees again, least_squares.cc).
  struct Symbolic {
    int n = 0;
    std::vector<int> first;              // Supernode s: columns [first[s], first[s + 1]).
    std::vector<int> of_column;          // The supernode of each column.
    std::vector<int> row_start;          // Rows of supernode s: rows[row_start[s] .. row_start[s + 1]).
    std::vector<int> rows;               // Its own columns first, then the rows below, increasing.
    std::vector<long long> panel_start;  // Its dense panel (rows x columns, column-major) in panel_.
    // The parts: supernodes [0, part_end[0]), [part_end[0], part_end[1]),
    // then the separator's, whose columns start at separator (all 0: one
    // part, the separator's).
    int part_end[2] = {0, 0};
    int separator = 0;
    std::vector<int> separator_row;  // Per supernode: its first row in the separator (a part's, else 0).
  };
  const Symbolic& symbolic() const { return sym_; }
  // As Analyse of the pattern `sym` was found for (outer, inner: that pattern, kept by the caller).
  void Adopt(const Symbolic& sym, const int* outer, const int* inner);

  int num_supernodes() const { return static_cast<int>(sym_.first.size()) - 1; }
  long long nonzeros() const {
    return sym_.panel_start.empty() ? 0 : sym_.panel_start.back();
  }  // Stored entries of L (panels).
  bool has_parts() const { return sym_.part_end[0] > 0; }

 private:
  bool Factorise(const double* values, double* forward, const RunBoth* both);
  void Prepare();  // The panels' storage and the factorisation's scratch, for the structure found.
  // Supernodes [begin, end) of part `part` (0 or 1), or of the separator
  // (part 2, after both parts: their updates come from both lists).
  bool FactoriseRange(int begin, int end, int part, const double* values, double* forward);
  // L y = b for supernode s's columns (after those before it); a part's
  // products for the separator's rows are added up in `separator` instead.
  void Forward(int s, double* b, double* separator) const;
  void Backward(int s, double* b) const;  // L' x = y for them (after those after it).
  // Forward for the parts then the separator's rows, on one thread.
  void ForwardAll(double* b) const;
  void BackwardAll(double* b, const RunBoth* both) const;

  const int* outer_ = nullptr;  // A's pattern (the caller keeps it).
  const int* inner_ = nullptr;
  Symbolic sym_;
  // Not initialised: Factorise fills each panel before use. Aligned to 64
  // bytes like every buffer Eigen works on here: Eigen's vector kernels
  // start with scalars up to the first aligned element, so the rounding
  // would follow where the heap (of whichever thread) put a buffer.
  struct Free {
    void operator()(double* p) const { std::free(p); }
  };
  std::unique_ptr<double[], Free> panel_;
  // Scratch for Factorise, per part (the separator's is part 0's); head_
  // lists the supernodes with updates due for each, one list per part.
  std::vector<int> relative_[2], head_[2], next_, cursor_;
  AlignedVector update_[2];
  std::vector<double> forward_separator_[2];
};

}  // namespace gaitlift::reconstruct
