// The leg observations' cost function with a narrow Jacobian.
//
// A leg's points depend on the two heading windows only through three
// interpolated angles (pelvis heading, the leg plane's heading, its tilt),
// and on six of the globals (three without feet), and the sway through the
// tilt. Ceres's AutoDiffCostFunction would carry derivatives for every entry
// of every block through the chain; here the chain's derivatives by hand
// (leg_chain.h) cover those 18 (13), and the window and sway columns follow
// by the chain rule through the interpolation weights and the frame's
// stance (Blend).
#pragma once

#include <ceres/ceres.h>

#include <array>

#include "../least_squares.h"
#include "leg_chain.h"
#include "leg_model.h"

namespace gaitlift::reconstruct::model {

template <bool kFeet>
class LegObservationCost final
    : public std::conditional_t<kFeet,
                                ceres::SizedCostFunction<LegObservations<true>::kResiduals, kNumMid, 2, 1, 1,
                                                         kNumWindow, kNumWindow, kNumGlobals>,
                                ceres::SizedCostFunction<LegObservations<false>::kResiduals, kNumMid, 2,
                                                         kNumWindow, kNumWindow, kNumGlobals>>,
      public DependsOnEntries {
 public:
  static constexpr int kResiduals = LegObservations<kFeet>::kResiduals;
  explicit LegObservationCost(const LegPoints& points) : obs_(points) {
    if constexpr (kFeet) {
      used_ = {kHalfWidth, kScale, kThighRatio, kToeLength, kHeelLength, kToeOutLeft + points.side};
    } else {
      used_ = {kHalfWidth, kScale, kThighRatio};
    }
  }

  uint32_t UsedEntries(int block) const override {
    constexpr int kWa = kFeet ? 4 : 2;
    if (block == kWa || block == kWa + 1) return LegWindowEntries(obs_.side);
    if (block == kWa + 2) {
      uint32_t used = 0;
      for (int g : used_) used |= Bit(g);
      return used | Bit(kSway);
    }
    return ~0u;
  }

  bool Evaluate(const double* const* p, double* residuals, double** jacobians) const override {
    constexpr int kWa = kFeet ? 4 : 2;  // Parameter block indices.
    const double* mid = p[0];
    const double* leg = p[1];
    const double* toe = kFeet ? p[2] : nullptr;
    const double* heel = kFeet ? p[3] : nullptr;
    const double* wa = p[kWa];
    const double* wb = p[kWa + 1];
    const double* glob = p[kWa + 2];
    const int side = obs_.side;
    const Blend& w = obs_.w;
    double angles[3];
    WindowAngles(wa, wb, w, glob, side, &angles[0], &angles[1], &angles[2]);
    if (jacobians == nullptr) {
      obs_.Points(mid, leg, toe, heel, FrameFromAngles(mid, angles[0], angles[1], angles[2], side), glob, residuals);
      return true;
    }

    // The chain's slots: mid, leg, [toe, heel], heading, psi, tilt, then the globals used.
    LegChain<kFeet> chain;
    chain.Compute(mid, leg, kFeet ? toe[0] : 0.0, kFeet ? heel[0] : 0.0, angles[0], angles[1], angles[2], glob, side);
    using Row = std::array<double, kDims>;
    std::array<Row, kResiduals> v;
    for (int k = 0; k < LegChain<kFeet>::kPoints; ++k) {
      if (!obs_.seen[k]) {
        residuals[2 * k] = residuals[2 * k + 1] = 0.0;
        v[2 * k].fill(0.0);
        v[2 * k + 1].fill(0.0);
        continue;
      }
      Eigen::Matrix<double, 2, 3> dr_dp;
      ProjectRobust(*obs_.cam, chain.p[k], obs_.uv[2 * k], obs_.uv[2 * k + 1], obs_.InvSigma(k), obs_.cauchy_c2,
                    residuals + 2 * k, &dr_dp);
      Eigen::Map<Eigen::Matrix<double, 2, kDims, Eigen::RowMajor>>(v[2 * k].data()) = dr_dp * chain.d[k];
    }
    constexpr int k_angles = LegChain<kFeet>::kAngles, k_glob = LegChain<kFeet>::kGlob;

    auto put = [&](int block, int size, auto column) {
      double* jac = jacobians[block];
      if (jac == nullptr) return;
      for (int row = 0; row < kResiduals; ++row) {
        for (int c = 0; c < size; ++c) jac[row * size + c] = column(v[row], c);
      }
    };
    put(0, kNumMid, [](const auto& v, int c) { return v[c]; });
    put(1, 2, [](const auto& v, int c) { return v[kNumMid + c]; });
    if constexpr (kFeet) {
      put(2, 1, [](const auto& v, int) { return v[kNumMid + 2]; });
      put(3, 1, [](const auto& v, int) { return v[kNumMid + 3]; });
    }
    for (int b = 0; b < 2; ++b) {
      const double weight = w.Share(b);
      put(kWa + b, kNumWindow, [&](const auto& v, int c) {
        return WindowDerivative(c, weight, side, v[k_angles], v[k_angles + 1], v[k_angles + 2]);
      });
    }
    put(kWa + 2, kNumGlobals, [&](const auto& v, int c) {
      for (int i = 0; i < kNumUsedGlobals; ++i) {
        if (used_[i] == c) return v[k_glob + i];
      }
      if (c == kSway) return v[k_angles + 2] * w.Sway(side);
      return 0.0;
    });
    return true;
  }

 private:
  // Globals the points depend on: the feet add the foot lengths and the
  // side's toe-out.
  static constexpr int kNumUsedGlobals = kFeet ? 6 : 3;
  static constexpr int kDims = LegChain<kFeet>::kDims;
  static_assert(kDims == kNumMid + 2 + (kFeet ? 2 : 0) + 3 + kNumUsedGlobals);

  LegObservations<kFeet> obs_;
  std::array<int, kNumUsedGlobals> used_{};  // Their indices in the globals block, in chain-slot order.
};

}  // namespace gaitlift::reconstruct::model
