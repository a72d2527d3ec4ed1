// Automatic differentiation over the parameters a residual depends on.
//
// Ceres's AutoDiffCostFunction carries a derivative slot for every entry of
// every parameter block. The ankle costs touch two heading windows and the
// globals but depend on three or four of each window's six entries and on
// three or four of the eight globals; the rest are constants to them. Here
// each block says which of its entries are variables (a bit mask), the jets
// have slots for those only, and the Jacobian's other columns are zero. The
// functors are the same templated ones the autodiff form runs, so the two
// agree to rounding (tests/unit/reconstruct/narrow_autodiff_test.cc).
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <cassert>
#include <cstdint>

#include "../least_squares.h"
#include "leg_model.h"

namespace gaitlift::reconstruct::model {

// Evaluates f(blocks, residuals) on jets of kDims slots: entry i of block b
// gets a slot when bit i of used[b] is set (kDims must equal the set bits).
template <int kDims, int kResiduals, int kBlocks, int kTotal, typename F>
void EvaluateNarrow(const std::array<int, kBlocks>& sizes, const std::array<uint32_t, kBlocks>& used,
                    const double* const* p, double* residuals, double** jacobians, const F& f) {
  using J = ceres::Jet<double, kDims>;
  std::array<J, kTotal> x;
  std::array<int, kTotal> slot;
  std::array<const J*, kBlocks> blocks;
  int o = 0, k = 0;
  for (int b = 0; b < kBlocks; ++b) {
    blocks[b] = x.data() + o;
    for (int i = 0; i < sizes[b]; ++i, ++o) {
      if (used[b] >> i & 1u) {
        x[o] = J(p[b][i], k);
        slot[o] = k++;
      } else {
        x[o] = J(p[b][i]);
        slot[o] = -1;
      }
    }
  }
  assert(k == kDims);
  std::array<J, kResiduals> r;
  f(blocks.data(), r.data());
  for (int row = 0; row < kResiduals; ++row) residuals[row] = r[row].a;
  o = 0;
  for (int b = 0; b < kBlocks; ++b) {
    double* jac = jacobians[b];
    if (jac != nullptr) {
      for (int row = 0; row < kResiduals; ++row) {
        for (int c = 0; c < sizes[b]; ++c) {
          const int s = slot[o + c];
          jac[row * sizes[b] + c] = s >= 0 ? r[row].v[s] : 0.0;
        }
      }
    }
    o += sizes[b];
  }
}

constexpr uint32_t Bit(int i) { return 1u << i; }
constexpr uint32_t All(int n) { return (1u << n) - 1u; }
// The window entries one leg's frame depends on.
constexpr uint32_t LegWindowEntries(int side) {
  return Bit(kHeading) | Bit(kTiltLeft + side) | Bit(kYawLeft + side);
}
// The globals a leg's hip, knee and ankle depend on.
constexpr uint32_t kLegGlobals = Bit(kHalfWidth) | Bit(kScale) | Bit(kThighRatio);

// The stance ankle stays put (AnkleSlip): jets of 23 instead of 34.
class AnkleSlipCost final : public ceres::SizedCostFunction<2, kNumMid, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals>,
                            public DependsOnEntries {
 public:
  explicit AnkleSlipCost(const AnkleSlip& slip) : slip_(slip) {}

  uint32_t UsedEntries(int block) const override {
    constexpr uint32_t kAll[7] = {All(kNumMid), All(kNumMid), All(2), All(2), 0u, 0u, kLegGlobals};
    return block == 4 || block == 5 ? LegWindowEntries(slip_.side) : kAll[block];
  }

  bool Evaluate(const double* const* p, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) return slip_(p[0], p[1], p[2], p[3], p[4], p[5], p[6], residuals);
    const uint32_t win = LegWindowEntries(slip_.side);
    EvaluateNarrow<23, 2, 7, 2 * kNumMid + 4 + 2 * kNumWindow + kNumGlobals>(
        {kNumMid, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals},
        {All(kNumMid), All(kNumMid), All(2), All(2), win, win, kLegGlobals}, p, residuals, jacobians,
        [&](const auto* const* b, auto* r) { slip_(b[0], b[1], b[2], b[3], b[4], b[5], b[6], r); });
    return true;
  }

 private:
  AnkleSlip slip_;
};

// The lower ankle stands on the floor (FloorCost). Only the lower leg's
// chain is differentiated (the other's derivatives are zero, as in the
// autodiff form): jets of 19 instead of 29, over one leg instead of two.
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
    const int low = AnkleHeight(p, 0) < AnkleHeight(p, 1) ? 0 : 1;  // The branch the autodiff form takes.
    const uint32_t win = LegWindowEntries(low) | Bit(kFloor);
    EvaluateNarrow<19, 1, 6, kNumMid + 4 + 2 * kNumWindow + kNumGlobals>(
        {kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals},
        {All(kNumMid), low == 0 ? All(2) : 0u, low == 1 ? All(2) : 0u, win, win, kLegGlobals | Bit(kAnkleHeight)}, p,
        residuals, jacobians, [&](const auto* const* b, auto* r) {
          const auto height = AnkleHeight(b, low);
          const auto level = (1.0 - floor_.w) * b[3][kFloor] + floor_.w * b[4][kFloor];
          r[0] = (height - b[5][kAnkleHeight] - level) * floor_.inv_sigma;
        });
    return true;
  }

 private:
  // The height of leg `side`'s ankle, from this cost's blocks (mid, legs, windows, globals).
  template <typename T>
  T AnkleHeight(const T* const* b, int side) const {
    const Frame<T> fr = LegFrame(b[0], b[3], b[4], floor_.w, side);
    return Ankle(Knee(Hip(b[0], fr, b[5], side), fr, b[1 + side], b[5]), fr, b[1 + side], b[5])[1];
  }

  FloorCost floor_;
};

}  // namespace gaitlift::reconstruct::model
