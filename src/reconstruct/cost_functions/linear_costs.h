// The solver's linear priors (leg_model.h's SecondDifference, Equal,
// ZeroPrior) with their constant Jacobians written out: no jets, and a
// zero prior says it depends on one entry of its block. Checked against
// Ceres's autodiff (tests/unit/reconstruct/ankle_costs_test.cc).
#pragma once

#include <ceres/ceres.h>

#include <cstdint>

#include "../least_squares.h"
#include "leg_model.h"

namespace gaitlift::reconstruct::model {

template <int N>
class SecondDifferenceCost final : public ceres::SizedCostFunction<N, N, N, N> {
 public:
  explicit SecondDifferenceCost(const SecondDifference<N>& d) : d_(d) {}
  bool Evaluate(const double* const* p, double* r, double** jacobians) const override {
    d_(p[0], p[1], p[2], r);
    if (jacobians == nullptr) return true;
    constexpr double kWeights[3] = {1.0, -2.0, 1.0};
    for (int b = 0; b < 3; ++b) {
      if (double* j = jacobians[b]) {
        for (int row = 0; row < N; ++row) {
          for (int c = 0; c < N; ++c) j[row * N + c] = row == c ? kWeights[b] * d_.inv_sigma[row] : 0.0;
        }
      }
    }
    return true;
  }

 private:
  SecondDifference<N> d_;
};

template <int N>
class EqualCost final : public ceres::SizedCostFunction<N, N, N> {
 public:
  explicit EqualCost(const Equal<N>& e) : e_(e) {}
  bool Evaluate(const double* const* p, double* r, double** jacobians) const override {
    e_(p[0], p[1], r);
    if (jacobians == nullptr) return true;
    for (int b = 0; b < 2; ++b) {
      if (double* j = jacobians[b]) {
        for (int row = 0; row < N; ++row) {
          for (int c = 0; c < N; ++c) j[row * N + c] = row == c ? (b == 0 ? 1.0 : -1.0) * e_.inv_sigma : 0.0;
        }
      }
    }
    return true;
  }

 private:
  Equal<N> e_;
};

template <int N>
class TowardCost final : public ceres::SizedCostFunction<N, N> {
 public:
  explicit TowardCost(const Toward<N>& t) : t_(t) {}
  bool Evaluate(const double* const* p, double* r, double** jacobians) const override {
    t_(p[0], r);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int row = 0; row < N; ++row) {
        for (int c = 0; c < N; ++c) jacobians[0][row * N + c] = row == c ? t_.inv_sigma : 0.0;
      }
    }
    return true;
  }

 private:
  Toward<N> t_;
};

class ZeroPriorCost final : public ceres::SizedCostFunction<1, kNumMid>, public DependsOnEntries {
 public:
  explicit ZeroPriorCost(const ZeroPrior& z) : z_(z) {}
  uint32_t UsedEntries(int) const override { return 1u << z_.index; }
  bool Evaluate(const double* const* p, double* r, double** jacobians) const override {
    z_(p[0], r);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int c = 0; c < kNumMid; ++c) jacobians[0][c] = c == z_.index ? z_.inv_sigma : 0.0;
    }
    return true;
  }

 private:
  ZeroPrior z_;
};

}  // namespace gaitlift::reconstruct::model
