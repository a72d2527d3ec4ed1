// The supernodal Cholesky against Eigen's dense one on sparse symmetric
// positive definite matrices shaped like the solver's (a band, scattered
// links, dense last rows; two parts and a separator), and its refusal of an
// indefinite one.
#include "sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>
#include <functional>
#include <random>
#include <thread>
#include <vector>

namespace gaitlift::reconstruct {
namespace {

// A = B'B + I over a random sparse B: symmetric positive definite.
Eigen::MatrixXd MakeMatrix(int n, int band, int links, int dense, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> col(0, n - 1);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = std::max(0, i - band); j <= i; ++j) {
      if (u(rng) > 0.3) b(i, j) = u(rng);
    }
    for (int k = 0; k < links; ++k) b(i, col(rng)) = u(rng);
    for (int j = n - dense; j < n; ++j) b(i, j) = u(rng);
  }
  return b.transpose() * b + Eigen::MatrixXd::Identity(n, n);
}

struct Lower {  // The compressed lower triangle of a dense matrix.
  std::vector<int> outer, inner;
  std::vector<double> values;
  explicit Lower(const Eigen::MatrixXd& a) {
    const int n = static_cast<int>(a.rows());
    outer.push_back(0);
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) {
        if (a(i, j) != 0.0 || i == j) {
          inner.push_back(i);
          values.push_back(a(i, j));
        }
      }
      outer.push_back(static_cast<int>(inner.size()));
    }
  }
};

TEST(SupernodalCholesky, SolvesLikeADenseCholesky) {
  int case_index = 0;
  for (auto [n, band, links, dense] : {std::array{1, 0, 0, 0}, std::array{40, 3, 0, 0}, std::array{300, 12, 0, 8},
                                       std::array{300, 25, 1, 0}, std::array{500, 6, 2, 5}, std::array{200, 0, 0, 0}}) {
    const Eigen::MatrixXd a = MakeMatrix(n, band, links, dense, 11u + case_index++);
    const Lower l(a);
    SupernodalCholesky chol;
    chol.Analyse(n, l.outer.data(), l.inner.data());
    EXPECT_LE(chol.num_supernodes(), n);
    for (int round = 0; round < 2; ++round) {  // The analysis serves new values on the same pattern.
      const Eigen::MatrixXd scaled = a * (round + 1.0);
      const Lower ls(scaled);
      ASSERT_TRUE(chol.Factorise(ls.values.data()));
      const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
      Eigen::VectorXd x = rhs;
      chol.Solve(&x);
      const Eigen::VectorXd expected = scaled.llt().solve(rhs);
      EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + expected.lpNorm<Eigen::Infinity>()))
          << "n " << n << " band " << band;
      // The fused form does the same arithmetic in the same order: the same bits.
      Eigen::VectorXd fused = rhs;
      ASSERT_TRUE(chol.FactoriseAndSolve(ls.values.data(), &fused));
      for (int i = 0; i < n; ++i) ASSERT_EQ(fused[i], x[i]) << "n " << n << " entry " << i;
    }
  }
}

// Two bands that share no entry, then a few dense last rows (a separator):
// the parts are factorised apart, on two threads or one, to the same bits,
// and to a dense Cholesky's solution.
TEST(SupernodalCholesky, TwoPartsAndASeparatorSolveAlikeOnTwoThreads) {
  const int a = 150, b = 290, n = 300;
  Eigen::MatrixXd m = MakeMatrix(n, 10, 0, 10, 7);
  for (int i = a; i < b; ++i) {
    for (int j = 0; j < a; ++j) m(i, j) = m(j, i) = 0.0;  // No entry between the parts.
  }
  const Lower l(m);
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd expected = m.llt().solve(rhs);
  const SupernodalCholesky::RunBoth threads = [](const std::function<void()>& first,
                                                 const std::function<void()>& second) {
    std::thread t(second);
    first();
    t.join();
  };
  SupernodalCholesky parted, whole;
  parted.Analyse(n, l.outer.data(), l.inner.data(), a, b);
  whole.Analyse(n, l.outer.data(), l.inner.data());
  EXPECT_TRUE(parted.has_parts());
  EXPECT_FALSE(whole.has_parts());
  Eigen::VectorXd one = rhs, two = rhs, apart = rhs, plain = rhs;
  ASSERT_TRUE(parted.FactoriseAndSolve(l.values.data(), &one));
  ASSERT_TRUE(parted.FactoriseAndSolve(l.values.data(), &two, &threads));
  ASSERT_TRUE(parted.Factorise(l.values.data(), &threads));
  parted.Solve(&apart);
  ASSERT_TRUE(whole.FactoriseAndSolve(l.values.data(), &plain));
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(one[i], two[i]) << i;
    ASSERT_EQ(one[i], apart[i]) << i;
  }
  EXPECT_LT((one - expected).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + expected.lpNorm<Eigen::Infinity>()));
  EXPECT_LT((plain - expected).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + expected.lpNorm<Eigen::Infinity>()));
  // Parts that do share an entry are taken as one matrix.
  Eigen::MatrixXd touching = m;
  touching(a + 5, 3) = touching(3, a + 5) = 0.1;
  const Lower lt(touching);
  SupernodalCholesky t;
  t.Analyse(n, lt.outer.data(), lt.inner.data(), a, b);
  EXPECT_FALSE(t.has_parts());
  Eigen::VectorXd x = rhs;
  ASSERT_TRUE(t.FactoriseAndSolve(lt.values.data(), &x, &threads));
  const Eigen::VectorXd xt = touching.llt().solve(rhs);
  EXPECT_LT((x - xt).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + xt.lpNorm<Eigen::Infinity>()));
}

TEST(SupernodalCholesky, RefusesAnIndefiniteMatrix) {
  Eigen::MatrixXd a = MakeMatrix(60, 4, 0, 0, 5);
  a(30, 30) = -50.0;
  const Lower l(a);
  SupernodalCholesky chol;
  chol.Analyse(60, l.outer.data(), l.inner.data());
  EXPECT_FALSE(chol.Factorise(l.values.data()));
  Eigen::VectorXd b = Eigen::VectorXd::Ones(60);
  EXPECT_FALSE(chol.FactoriseAndSolve(l.values.data(), &b));
}

}  // namespace
}  // namespace gaitlift::reconstruct
