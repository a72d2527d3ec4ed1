// The ankle costs and the linear priors with hand-made Jacobians agree with
// Ceres's autodiff over every parameter (cost_function_compare.h).
#include "cost_functions/ankle_costs.h"
#include "cost_functions/linear_costs.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cost_function_compare.h"

namespace gaitlift::reconstruct::model {
namespace {

struct Params {
  std::vector<std::vector<double>> blocks;
  std::vector<const double*> pointers() const {
    std::vector<const double*> p;
    for (const auto& b : blocks) p.push_back(b.data());
    return p;
  }
};

std::vector<double> Mid(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {0.2 * u(rng), 0.9 + 0.1 * u(rng), 0.3 * u(rng), 0.1 * u(rng), 0.05 * u(rng)};
}
std::vector<double> Leg(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {0.4 * u(rng), 0.6 + 0.3 * u(rng)};
}
std::vector<double> Window(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> w(kNumWindow);
  for (double& x : w) x = 0.2 * u(rng);
  w[kHeading] += 1.2;
  return w;
}
// One value per GlobalIndex entry (splays, a moving belt and the sway
// included, so their derivatives are compared too); the block is
// kNumGlobals long. The costs' frames stand partly alone (Blend::alone), so
// the sway moves their tilts.
static_assert(kNumGlobals == 15, "give the new global a test value");
const std::vector<double> kGlobals = {0.09, 0.86, 0.5, 0.14, 0.07, 0.035, 0.1, 0.15,
                                      0.2,  0.15, 0.3, -0.1, 0.04, 0.05,  0.06};

TEST(AnkleCosts, AnkleSlipMatchesAutodiff) {
  for (int side : {0, 1}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      std::mt19937 rng(seed);
      const AnkleSlip slip{Blend(0.3, 0.8), Blend(0.35, -0.6), side, 40.0, 0.05};
      Params x{{Mid(rng), Mid(rng), Leg(rng), Leg(rng), Window(rng), Window(rng), kGlobals}};
      ceres::AutoDiffCostFunction<AnkleSlip, 2, kNumMid, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals> reference(
          new AnkleSlip(slip));
      AnkleSlipCost narrow(slip);
      ExpectSameAsReference(reference, narrow, x.pointers());
    }
  }
}

// The floor costs' branches: which side's point is the lower, and that point
// above or below its height over the windows' level; each must occur.
struct FloorBranches {
  static constexpr double kLevel = 0.4 * 0.02 + 0.6 * -0.01;  // The windows' floors 0.02 / -0.01 at w 0.6.
  int lower[2] = {0, 0}, below = 0, above = 0;
  // The height global that puts the lower of yl, yr `offset` over the level.
  double Place(double yl, double yr, double offset) {
    ++lower[yl < yr ? 0 : 1];
    ++(offset < 0 ? below : above);
    return std::min(yl, yr) - kLevel - offset;
  }
  void ExpectAllSeen() const {
    EXPECT_GT(lower[0], 0);
    EXPECT_GT(lower[1], 0);
    EXPECT_GT(below, 0);
    EXPECT_GT(above, 0);
  }
};

// The narrow cost's Jacobians are autodiff's, and its residual is the offset
// over the sigma of its side.
void ExpectFloorCost(const ceres::CostFunction& reference, const ceres::CostFunction& narrow, const Params& x,
                     double offset, double inv_sigma, double inv_sigma_below) {
  ExpectSameAsReference(reference, narrow, x.pointers());
  double r = 0;
  ASSERT_TRUE(narrow.Evaluate(x.pointers().data(), &r, nullptr));
  EXPECT_NEAR(r, offset * (offset < 0 ? inv_sigma_below : inv_sigma), 1e-9);
}

TEST(AnkleCosts, AnkleFloorMatchesAutodiffWhicheverLegIsLowerAboveOrBelowTheLevel) {
  FloorBranches seen;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    const FloorCost floor{Blend(0.6, 0.7), 25.0, 80.0};
    Params x{{Mid(rng), Leg(rng), Leg(rng), Window(rng), Window(rng), kGlobals}};
    x.blocks[3][kFloor] = 0.02;
    x.blocks[4][kFloor] = -0.01;
    const Frame<double> fl =
        LegFrame(x.blocks[0].data(), x.blocks[3].data(), x.blocks[4].data(), floor.w, kGlobals.data(), 0);
    const Frame<double> fr =
        LegFrame(x.blocks[0].data(), x.blocks[3].data(), x.blocks[4].data(), floor.w, kGlobals.data(), 1);
    const double yl = Ankle(Knee(Hip(x.blocks[0].data(), fl, kGlobals.data(), 0), fl, x.blocks[1].data(), kGlobals.data()),
                            fl, x.blocks[1].data(), kGlobals.data())[1];
    const double yr =
        Ankle(Knee(Hip(x.blocks[0].data(), fr, kGlobals.data(), 1), fr, x.blocks[2].data(), kGlobals.data()), fr,
              x.blocks[2].data(), kGlobals.data())[1];
    const double offset = seed % 3 == 0 ? 0.03 : -0.03;  // Ankle above (+) or below (-) the level.
    x.blocks[5][kAnkleHeight] = seen.Place(yl, yr, offset);
    ceres::AutoDiffCostFunction<FloorCost, 1, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals> reference(
        new FloorCost(floor));
    ExpectFloorCost(reference, AnkleFloorCost(floor), x, offset, 25.0, 80.0);
  }
  seen.ExpectAllSeen();
}

TEST(AnkleCosts, ToeFloorMatchesAutodiffWhicheverToeIsLowerAboveOrBelowTheLevel) {
  FloorBranches seen;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const ToeFloor floor{Blend(0.6, -0.9), 25.0, 50.0};
    Params x{
        {Mid(rng), Leg(rng), Leg(rng), {1.2 + 0.3 * u(rng)}, {1.2 + 0.3 * u(rng)}, Window(rng), Window(rng), kGlobals}};
    x.blocks[5][kFloor] = 0.02;
    x.blocks[6][kFloor] = -0.01;
    const double* g = kGlobals.data();
    const double yl = ToeHeight(x.blocks[0].data(), x.blocks[1].data(), x.blocks[3].data(), x.blocks[5].data(),
                                x.blocks[6].data(), floor.w, g, 0);
    const double yr = ToeHeight(x.blocks[0].data(), x.blocks[2].data(), x.blocks[4].data(), x.blocks[5].data(),
                                x.blocks[6].data(), floor.w, g, 1);
    const double offset = seed % 3 == 0 ? 0.03 : -0.03;  // Toe above (+) or below (-) its height over the level.
    x.blocks[7][kToeFloor] = seen.Place(yl, yr, offset);
    ceres::AutoDiffCostFunction<ToeFloor, 1, kNumMid, 2, 2, 1, 1, kNumWindow, kNumWindow, kNumGlobals> reference(
        new ToeFloor(floor));
    ExpectFloorCost(reference, ToeFloorCost(floor), x, offset, 25.0, 50.0);
  }
  seen.ExpectAllSeen();
}

TEST(AnkleCosts, HipPendulumMatchesAutodiffInSingleAndDoubleSupportAndWithout) {
  for (const std::array<double, 2> share : {std::array<double, 2>{1.0, 0.0}, std::array<double, 2>{0.0, 1.0},
                                            std::array<double, 2>{0.5, 0.5}, std::array<double, 2>{0.0, 0.0}}) {
    for (unsigned seed : {1u, 2u}) {
      std::mt19937 rng(seed);
      const HipPendulum pendulum{share, Blend(0.3, share[0] - share[1]), 0.012, 40.0};
      Params x{{Mid(rng), Mid(rng), Mid(rng), Leg(rng), Leg(rng), Window(rng), Window(rng), kGlobals}};
      ceres::AutoDiffCostFunction<HipPendulum, 2, kNumMid, kNumMid, kNumMid, 2, 2, kNumWindow, kNumWindow, kNumGlobals>
          reference(new HipPendulum(pendulum));
      HipPendulumCost narrow(pendulum);
      ExpectSameAsReference(reference, narrow, x.pointers());
      // Neither foot standing: a plain second difference of the horizontal mid-hip.
      if (share[0] + share[1] > 0) continue;
      double r[2];
      ASSERT_TRUE(narrow.Evaluate(x.pointers().data(), r, nullptr));
      EXPECT_NEAR(r[0], 40.0 * (x.blocks[0][0] - 2 * x.blocks[1][0] + x.blocks[2][0]), 1e-12);
      EXPECT_NEAR(r[1], 40.0 * (x.blocks[0][2] - 2 * x.blocks[1][2] + x.blocks[2][2]), 1e-12);
    }
  }
}

TEST(LinearCosts, SecondDifferenceAndEqualMatchAutodiff) {
  std::mt19937 rng(4);
  const SecondDifference<kNumMid> d{{3.0, 3.0, 3.0, 0.5, 0.25}};
  Params x{{Mid(rng), Mid(rng), Mid(rng)}};
  ceres::AutoDiffCostFunction<SecondDifference<kNumMid>, kNumMid, kNumMid, kNumMid, kNumMid> ref_d(
      new SecondDifference<kNumMid>(d));
  ExpectSameAsReference(ref_d, SecondDifferenceCost<kNumMid>(d), x.pointers());
  const Equal<2> e{7.0};
  Params y{{Leg(rng), Leg(rng)}};
  ceres::AutoDiffCostFunction<Equal<2>, 2, 2, 2> ref_e(new Equal<2>(e));
  ExpectSameAsReference(ref_e, EqualCost<2>(e), y.pointers());
}

TEST(LinearCosts, ZeroPriorDependsOnItsEntryOnly) {
  std::mt19937 rng(5);
  const std::vector<double> mid = Mid(rng);
  for (int index : {kPelvisYaw, kPelvisRoll}) {
    const ZeroPrior z{index, 4.0};
    ceres::AutoDiffCostFunction<ZeroPrior, 1, kNumMid> ref(new ZeroPrior(z));
    const ZeroPriorCost cost(z);
    double ra = 0, rb = 0, ja[kNumMid], jb[kNumMid];
    double* pa[] = {ja};
    double* pb[] = {jb};
    const double* p[] = {mid.data()};
    ASSERT_TRUE(ref.Evaluate(p, &ra, pa));
    ASSERT_TRUE(cost.Evaluate(p, &rb, pb));
    EXPECT_DOUBLE_EQ(ra, rb);
    for (int c = 0; c < kNumMid; ++c) {
      EXPECT_DOUBLE_EQ(ja[c], jb[c]);
      EXPECT_EQ(cost.UsedEntries(0) >> c & 1u, c == index ? 1u : 0u);
    }
  }
}

}  // namespace
}  // namespace gaitlift::reconstruct::model
