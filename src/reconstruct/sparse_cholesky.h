// A supernodal sparse Cholesky factorisation for the minimiser's normal
// equations; private to the module.
//
// Columns of L with the same structure below them (a parameter block's,
// often a whole frame's) are kept together as one dense panel, and the
// factorisation works panel by panel with dense products (left-looking, as
// in Ng & Peyton, Block sparse Cholesky algorithms on advanced uniprocessor
// computers, SIAM J. Sci. Comput. 14, 1993). The matrix comes in the order
// it is to be factorised in (the minimiser orders its variables by time).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace gaitlift::reconstruct {

class SupernodalCholesky {
 public:
  // The pattern of A's lower triangle, compressed columns: column j holds
  // rows >= j in increasing order, the diagonal first.
  void Analyse(int n, const int* outer, const int* inner);
  // L L' = A for values on that pattern; false when A is not positive definite.
  bool Factorise(const double* values) { return Factorise(values, nullptr); }
  // x = A^-1 b, in place.
  void Solve(Eigen::VectorXd* b) const;
  // Both at once, b = A^-1 b in place (b is left undefined when false): L y = b
  // is solved panel by panel as each is factorised, while the panel is still
  // in cache, instead of in a second pass over all of L. The same arithmetic
  // in the same order as Factorise then Solve.
  bool FactoriseAndSolve(const double* values, Eigen::VectorXd* b);

  int num_supernodes() const { return static_cast<int>(first_.size()) - 1; }
  long long nonzeros() const { return panel_start_.empty() ? 0 : panel_start_.back(); }  // Stored entries of L (panels).

 private:
  bool Factorise(const double* values, double* forward);
  void Forward(int s, double* b) const;   // L y = b for supernode s's columns (after those before it).
  void Backward(int s, double* b) const;  // L' x = y for them (after those after it).

  int n_ = 0;
  const int* outer_ = nullptr;  // A's pattern (the caller keeps it).
  const int* inner_ = nullptr;
  std::vector<int> first_;      // Supernode s: columns [first_[s], first_[s + 1]).
  std::vector<int> of_column_;  // The supernode of each column.
  std::vector<int> row_start_;  // Rows of supernode s: rows_[row_start_[s] .. row_start_[s + 1]).
  std::vector<int> rows_;       // Its own columns first, then the rows below, increasing.
  std::vector<long long> panel_start_;  // Its dense panel (rows x columns, column-major) in panel_.
  std::unique_ptr<double[]> panel_;  // Not initialised: Factorise fills each panel before use.
  // Scratch for Factorise.
  std::vector<int> relative_, head_, next_, cursor_;
  std::vector<double> update_;
};

}  // namespace gaitlift::reconstruct
