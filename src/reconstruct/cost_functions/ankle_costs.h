// The ankle costs (AnkleSlip, FloorCost and HipPendulum of leg_model.h) with Jacobians by
// hand: the leg chain's derivatives (leg_chain.h) mapped to the blocks.
//
// An ankle depends on the two heading windows only through three
// interpolated angles and on four of the globals (the sway through the
// tilt); Ceres's autodiff would carry derivatives for every entry of every
// block through the chain. They agree with that autodiff to
// rounding (tests/unit/reconstruct/ankle_costs_test.cc).
#pragma once

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cstdint>

#include "../least_squares.h"
#include "leg_chain.h"
#include "leg_model.h"

namespace gaitlift::reconstruct::model {

// One leg's ankle in one frame between windows a and b at weight w, with the
// chain's derivatives.
struct AnkleChain {
  using Chain = LegChain<false>;
  Chain chain;
  double sway = 0.0;  // d tilt / d glob[kSway] (the frame's Blend).
  void Compute(const double* mid, const double* leg, const double* wa, const double* wb, const Blend& w,
               const double* glob, int side) {
    double heading, psi, tilt;
    WindowAngles(wa, wb, w, glob, side, &heading, &psi, &tilt);
    chain.Compute(mid, leg, 0.0, 0.0, heading, psi, tilt, glob, side);
    sway = w.Sway(side);
  }
  const Eigen::Vector3d& ankle() const { return chain.p[2]; }
  // d ankle[axis] / d(slot).
  double D(int axis, int slot) const { return chain.d[2](axis, slot); }
  // d ankle[axis] / d(entry c of a window at interpolation weight `weight`).
  double DWindow(int axis, int c, double weight, int side) const {
    const int head = Chain::kAngles;
    return WindowDerivative(c, weight, side, D(axis, head), D(axis, head + 1), D(axis, head + 2));
  }
  // d ankle[axis] / d(global g).
  double DGlobal(int axis, int g) const {
    if (g == kHalfWidth) return D(axis, Chain::kGlob);
    if (g == kScale) return D(axis, Chain::kGlob + 1);
    if (g == kThighRatio) return D(axis, Chain::kGlob + 2);
    if (g == kSway) return D(axis, Chain::kAngles + 2) * sway;
    return 0.0;
  }
};

// The stance ankle stays put (AnkleSlip).
class AnkleSlipCost final : public ceres::SizedCostFunction<2, kNumMid, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals>,
                            public DependsOnEntries {
 public:
  explicit AnkleSlipCost(const AnkleSlip& slip) : slip_(slip) {}

  uint32_t UsedEntries(int block) const override {
    constexpr uint32_t kAll[7] = {All(kNumMid), All(kNumMid), All(2), All(2), 0u, 0u,
                                  kLegGlobals | Bit(kBeltX) | Bit(kBeltZ)};
    return block == 4 || block == 5 ? LegWindowEntries(slip_.side) : kAll[block];
  }

  bool Evaluate(const double* const* p, double* residuals, double** jacobians) const override {
    if (slip_.inv_sigma == 0.0) {  // A link weighted 0 (not both frames stand): nothing to compute.
      residuals[0] = residuals[1] = 0.0;
      for (int b = 0; jacobians != nullptr && b < 7; ++b) {
        if (jacobians[b] != nullptr) std::fill(jacobians[b], jacobians[b] + 2 * parameter_block_sizes()[b], 0.0);
      }
      return true;
    }
    if (jacobians == nullptr) return slip_(p[0], p[1], p[2], p[3], p[4], p[5], p[6], residuals);
    const int side = slip_.side;
    std::array<AnkleChain, 2> a;  // The earlier frame, the later.
    a[0].Compute(p[0], p[2], p[4], p[5], slip_.w0, p[6], side);
    a[1].Compute(p[1], p[3], p[4], p[5], slip_.w1, p[6], side);
    const double inv = slip_.inv_sigma;
    constexpr int kAxes[2] = {0, 2};  // Horizontal: x, z.
    const int belt[2] = {kBeltX, kBeltZ};
    for (int row = 0; row < 2; ++row) {
      residuals[row] = (a[1].ankle()[kAxes[row]] - a[0].ankle()[kAxes[row]] - p[6][belt[row]] * slip_.dt_s) * inv;
    }
    const double sign[2] = {-inv, inv};
    for (int f = 0; f < 2; ++f) {
      if (double* j = jacobians[f]) {  // mid
        for (int row = 0; row < 2; ++row) {
          for (int c = 0; c < kNumMid; ++c) j[row * kNumMid + c] = sign[f] * a[f].D(kAxes[row], c);
        }
      }
      if (double* j = jacobians[2 + f]) {  // leg
        for (int row = 0; row < 2; ++row) {
          for (int c = 0; c < 2; ++c) j[row * 2 + c] = sign[f] * a[f].D(kAxes[row], AnkleChain::Chain::kAlpha + c);
        }
      }
    }
    for (int b = 0; b < 2; ++b) {  // Windows a, b.
      double* j = jacobians[4 + b];
      if (j == nullptr) continue;
      for (int row = 0; row < 2; ++row) {
        for (int c = 0; c < kNumWindow; ++c) {
          double sum = 0.0;
          for (int f = 0; f < 2; ++f)
            sum += sign[f] * a[f].DWindow(kAxes[row], c, (f == 0 ? slip_.w0 : slip_.w1).Share(b), side);
          j[row * kNumWindow + c] = sum;
        }
      }
    }
    if (double* j = jacobians[6]) {
      const int belt[2] = {kBeltX, kBeltZ};
      for (int row = 0; row < 2; ++row) {
        for (int g = 0; g < kNumGlobals; ++g) {
          j[row * kNumGlobals + g] = g == belt[row] ? -slip_.dt_s * inv
                                                    : sign[1] * a[1].DGlobal(kAxes[row], g) + sign[0] * a[0].DGlobal(kAxes[row], g);
        }
      }
    }
    return true;
  }

 private:
  AnkleSlip slip_;
};

// The lower ankle stands on the floor (FloorCost). Only the lower leg's
// chain has derivatives (the other's are zero, as in the autodiff form).
class AnkleFloorCost final : public ceres::SizedCostFunction<1, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals>,
                             public DependsOnEntries {
 public:
  explicit AnkleFloorCost(const FloorCost& floor) : floor_(floor) {}

  // Either leg may be the lower one.
  uint32_t UsedEntries(int block) const override {
    constexpr uint32_t kWin = LegWindowEntries(0) | LegWindowEntries(1) | Bit(kFloor);
    constexpr uint32_t kUsed[6] = {All(kNumMid), All(2), All(2), kWin, kWin, kLegGlobals | Bit(kAnkleHeight)};
    return kUsed[block];
  }

  bool Evaluate(const double* const* p, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) return floor_(p[0], p[1], p[2], p[3], p[4], p[5], residuals);
    const int low = model::AnkleHeight(p[0], p[1], p[3], p[4], floor_.w, p[5], 0) <
                            model::AnkleHeight(p[0], p[2], p[3], p[4], floor_.w, p[5], 1)
                        ? 0
                        : 1;  // The branch the autodiff form takes.
    const Blend& w = floor_.w;
    AnkleChain a;
    a.Compute(p[0], p[1 + low], p[3], p[4], w, p[5], low);
    const double level = w.Mix(p[3][kFloor], p[4][kFloor]);
    const double above = a.ankle()[1] - p[5][kAnkleHeight] - level;
    const double inv = above < 0.0 ? floor_.inv_sigma_below : floor_.inv_sigma;  // The branch the autodiff form takes.
    residuals[0] = above * inv;
    if (double* j = jacobians[0]) {
      for (int c = 0; c < kNumMid; ++c) j[c] = inv * a.D(1, c);
    }
    for (int s = 0; s < 2; ++s) {
      if (double* j = jacobians[1 + s]) {
        for (int c = 0; c < 2; ++c) j[c] = s == low ? inv * a.D(1, AnkleChain::Chain::kAlpha + c) : 0.0;
      }
    }
    for (int b = 0; b < 2; ++b) {
      double* j = jacobians[3 + b];
      if (j == nullptr) continue;
      const double weight = w.Share(b);
      for (int c = 0; c < kNumWindow; ++c) {
        j[c] = c == kFloor ? -inv * weight : inv * a.DWindow(1, c, weight, low);
      }
    }
    if (double* j = jacobians[5]) {
      for (int g = 0; g < kNumGlobals; ++g) j[g] = g == kAnkleHeight ? -inv : inv * a.DGlobal(1, g);
    }
    return true;
  }

 private:
  FloorCost floor_;
};

// The lower toe on the floor (ToeFloor), as AnkleFloorCost with the feet's chain.
class ToeFloorCost final : public ceres::SizedCostFunction<1, kNumMid, 2, 2, 1, 1, kNumWindow, kNumWindow, kNumGlobals>,
                           public DependsOnEntries {
 public:
  explicit ToeFloorCost(const ToeFloor& floor) : floor_(floor) {}

  uint32_t UsedEntries(int block) const override {
    constexpr uint32_t kWin = LegWindowEntries(0) | LegWindowEntries(1) | Bit(kFloor);
    constexpr uint32_t kGlob = kLegGlobals | Bit(kToeLength) | Bit(kToeOutLeft) | Bit(kToeOutRight) | Bit(kToeFloor);
    constexpr uint32_t kUsed[8] = {All(kNumMid), All(2), All(2), All(1), All(1), kWin, kWin, kGlob};
    return kUsed[block];
  }

  bool Evaluate(const double* const* p, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) return floor_(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], residuals);
    using Chain = LegChain<true>;
    const Blend& w = floor_.w;
    Chain c[2];
    for (int side = 0; side < 2; ++side) {
      double heading, psi, tilt;
      WindowAngles(p[5], p[6], w, p[7], side, &heading, &psi, &tilt);
      c[side].Compute(p[0], p[1 + side], p[3 + side][0], 0.0, heading, psi, tilt, p[7], side);
    }
    const int low = c[0].p[3][1] < c[1].p[3][1] ? 0 : 1;  // The branch the autodiff form takes.
    const auto D = [&](int slot) { return c[low].d[3](1, slot); };
    const double level = w.Mix(p[5][kFloor], p[6][kFloor]);
    const double above = c[low].p[3][1] - p[7][kToeFloor] - level;
    const double inv = above < 0.0 ? floor_.inv_sigma_below : floor_.inv_sigma;
    residuals[0] = above * inv;
    if (double* j = jacobians[0]) {
      for (int k = 0; k < kNumMid; ++k) j[k] = inv * D(Chain::kMid + k);
    }
    for (int s = 0; s < 2; ++s) {
      if (double* j = jacobians[1 + s]) {
        for (int k = 0; k < 2; ++k) j[k] = s == low ? inv * D(Chain::kAlpha + k) : 0.0;
      }
      if (double* j = jacobians[3 + s]) j[0] = s == low ? inv * D(Chain::kToe) : 0.0;
    }
    for (int b = 0; b < 2; ++b) {
      double* j = jacobians[5 + b];
      if (j == nullptr) continue;
      const double weight = w.Share(b);
      for (int k = 0; k < kNumWindow; ++k) {
        j[k] = k == kFloor ? -inv * weight
                           : inv * WindowDerivative(k, weight, low, D(Chain::kAngles), D(Chain::kAngles + 1),
                                                    D(Chain::kAngles + 2));
      }
    }
    if (double* j = jacobians[7]) {
      for (int g = 0; g < kNumGlobals; ++g) j[g] = 0.0;
      j[kHalfWidth] = inv * D(Chain::kGlob);
      j[kScale] = inv * D(Chain::kGlob + 1);
      j[kThighRatio] = inv * D(Chain::kGlob + 2);
      j[kToeLength] = inv * D(Chain::kGlob + 3);
      j[kToeOutLeft + low] = inv * D(Chain::kGlob + 5);
      j[kToeFloor] = -inv;
      j[kSway] = inv * D(Chain::kAngles + 2) * w.Sway(low);
    }
    return true;
  }

 private:
  ToeFloor floor_;
};

// The mid-hip as an inverted pendulum over the stance ankles (HipPendulum).
// The offset from an ankle to the mid-hip does not depend on where the
// mid-hip is, only on the pelvis's turn and the leg's angles.
class HipPendulumCost final
    : public ceres::SizedCostFunction<2, kNumMid, kNumMid, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals>,
      public DependsOnEntries {
 public:
  explicit HipPendulumCost(const HipPendulum& pendulum) : pendulum_(pendulum) {}

  uint32_t UsedEntries(int block) const override {
    constexpr uint32_t kHorizontal = Bit(0) | Bit(2);
    constexpr uint32_t kUsed[8] = {kHorizontal,
                                   All(kNumMid),
                                   kHorizontal,
                                   All(2),
                                   All(2),
                                   LegWindowEntries(0) | LegWindowEntries(1),
                                   LegWindowEntries(0) | LegWindowEntries(1),
                                   kLegGlobals};
    return kUsed[block];
  }

  bool Evaluate(const double* const* p, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) return pendulum_(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], residuals);
    const Blend& w = pendulum_.w;
    const double inv = pendulum_.inv_sigma;
    constexpr int kAxes[2] = {0, 2};
    std::array<AnkleChain, 2> a;
    for (int side = 0; side < 2; ++side) {
      if (pendulum_.share[side] != 0.0) a[side].Compute(p[1], p[3 + side], p[5], p[6], w, p[7], side);
    }
    // k_dt2 * share: the weight of each leg's offset; `over_legs` sums a
    // per-leg quantity so weighted.
    const double k[2] = {pendulum_.k_dt2 * pendulum_.share[0], pendulum_.k_dt2 * pendulum_.share[1]};
    const auto over_legs = [&k](auto per_leg) {
      double sum = 0.0;
      for (int side = 0; side < 2; ++side) {
        if (k[side] != 0.0) sum += k[side] * per_leg(side);
      }
      return sum;
    };
    for (int row = 0; row < 2; ++row) {
      const int axis = kAxes[row];
      const double offset = over_legs([&](int side) { return p[1][axis] - a[side].ankle()[axis]; });
      residuals[row] = (p[0][axis] - 2.0 * p[1][axis] + p[2][axis] - offset) * inv;
    }
    for (int f : {0, 2}) {
      if (double* j = jacobians[f]) {
        for (int row = 0; row < 2; ++row) {
          for (int c = 0; c < kNumMid; ++c) j[row * kNumMid + c] = c == kAxes[row] ? inv : 0.0;
        }
      }
    }
    // The rest: inv times the weighted ankles' derivatives, less the mid-hip's own terms.
    if (double* j = jacobians[1]) {
      for (int row = 0; row < 2; ++row) {
        const int axis = kAxes[row];
        for (int c = 0; c < kNumMid; ++c) {
          const double own = c == axis ? 1.0 : 0.0;
          j[row * kNumMid + c] = inv * (-2.0 * own + over_legs([&](int side) { return a[side].D(axis, c) - own; }));
        }
      }
    }
    for (int side = 0; side < 2; ++side) {
      if (double* j = jacobians[3 + side]) {
        for (int row = 0; row < 2; ++row) {
          for (int c = 0; c < 2; ++c) {
            j[row * 2 + c] =
                k[side] != 0.0 ? inv * k[side] * a[side].D(kAxes[row], AnkleChain::Chain::kAlpha + c) : 0.0;
          }
        }
      }
    }
    for (int b = 0; b < 2; ++b) {
      double* j = jacobians[5 + b];
      if (j == nullptr) continue;
      const double weight = w.Share(b);
      for (int row = 0; row < 2; ++row) {
        for (int c = 0; c < kNumWindow; ++c) {
          j[row * kNumWindow + c] =
              inv * over_legs([&](int side) { return a[side].DWindow(kAxes[row], c, weight, side); });
        }
      }
    }
    if (double* j = jacobians[7]) {
      for (int row = 0; row < 2; ++row) {
        for (int g = 0; g < kNumGlobals; ++g) {
          j[row * kNumGlobals + g] = inv * over_legs([&](int side) { return a[side].DGlobal(kAxes[row], g); });
        }
      }
    }
    return true;
  }

 private:
  HipPendulum pendulum_;
};

}  // namespace gaitlift::reconstruct::model
