// The narrow-Jacobian leg observation cost agrees with Ceres's autodiff over
// all parameters: same residuals, same Jacobian blocks (to rounding).
#include "cost_functions/leg_observation_cost.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace gaitlift::reconstruct::model {
namespace {

template <bool kFeet>
void Compare(int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pinhole cam;
  cam.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix() *
          Eigen::AngleAxisd(3.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cam.t = Eigen::Vector3d(0.1, 1.0, 5.0);
  cam.fx = cam.fy = 900;
  cam.cx = 320;
  cam.cy = 240;
  LegPoints o{&cam, 0.3, side, 1.0, 9.0, {}, {}};
  for (int k = 0; k < kNumLegPoints; ++k) {
    o.seen[k] = k != 1;  // The knee unseen: its residuals are zero in both.
    o.uv[2 * k] = 320 + 40 * u(rng);
    o.uv[2 * k + 1] = 240 + 40 * u(rng);
  }
  std::vector<double> mid = {0.2 * u(rng), 0.9 + 0.1 * u(rng), 0.3 * u(rng), 0.1 * u(rng), 0.05 * u(rng)};
  std::vector<double> leg = {0.4 * u(rng), 0.6 + 0.3 * u(rng)}, toe = {1.2 + 0.2 * u(rng)}, heel = {-0.6};
  std::vector<double> wa(kNumWindow), wb(kNumWindow), glob = {0.09, 0.86, 0.5, 0.14, 0.07, 0.035, 0.1, 0.15};
  for (int i = 0; i < kNumWindow; ++i) {
    wa[i] = 0.2 * u(rng);
    wb[i] = 0.2 * u(rng);
  }
  wa[kHeading] += 1.2;
  wb[kHeading] += 1.3;

  std::vector<const double*> params = {mid.data(), leg.data()};
  std::vector<int> sizes = {kNumMid, 2};
  if (kFeet) {
    params.insert(params.end(), {toe.data(), heel.data()});
    sizes.insert(sizes.end(), {1, 1});
  }
  params.insert(params.end(), {wa.data(), wb.data(), glob.data()});
  sizes.insert(sizes.end(), {kNumWindow, kNumWindow, kNumGlobals});

  using Auto = std::conditional_t<
      kFeet, ceres::AutoDiffCostFunction<LegObservations<true>, LegObservations<true>::kResiduals, kNumMid, 2, 1, 1,
                                         kNumWindow, kNumWindow, kNumGlobals>,
      ceres::AutoDiffCostFunction<LegObservations<false>, LegObservations<false>::kResiduals, kNumMid, 2, kNumWindow,
                                  kNumWindow, kNumGlobals>>;
  Auto reference(new LegObservations<kFeet>(o));
  LegObservationCost<kFeet> narrow(o);
  constexpr int kR = LegObservations<kFeet>::kResiduals;
  std::vector<std::vector<double>> ja(sizes.size()), jb(sizes.size());
  std::vector<double*> pa, pb;
  for (size_t i = 0; i < sizes.size(); ++i) {
    ja[i].assign(kR * sizes[i], 0);
    jb[i].assign(kR * sizes[i], 7);  // Every entry must be written.
    pa.push_back(ja[i].data());
    pb.push_back(jb[i].data());
  }
  double ra[kR], rb[kR];
  ASSERT_TRUE(reference.Evaluate(params.data(), ra, pa.data()));
  ASSERT_TRUE(narrow.Evaluate(params.data(), rb, pb.data()));
  for (int r = 0; r < kR; ++r) EXPECT_NEAR(ra[r], rb[r], 1e-12) << r;
  for (size_t i = 0; i < sizes.size(); ++i) {
    for (size_t e = 0; e < ja[i].size(); ++e) EXPECT_NEAR(ja[i][e], jb[i][e], 1e-9) << "block " << i << " entry " << e;
  }
  // Without Jacobians, and with a constant block (no Jacobian asked for it).
  double rc[kR];
  ASSERT_TRUE(narrow.Evaluate(params.data(), rc, nullptr));
  for (int r = 0; r < kR; ++r) EXPECT_NEAR(ra[r], rc[r], 1e-12) << r;
  pb[1] = nullptr;
  ASSERT_TRUE(narrow.Evaluate(params.data(), rc, pb.data()));
  for (size_t e = 0; e < ja[0].size(); ++e) EXPECT_NEAR(ja[0][e], jb[0][e], 1e-9);
}

TEST(LegObservationCost, MatchesAutodiffWithFeet) {
  for (int side : {0, 1}) {
    for (unsigned seed : {1u, 2u, 3u}) Compare<true>(side, seed);
  }
}

TEST(LegObservationCost, MatchesAutodiffWithoutFeet) {
  for (int side : {0, 1}) {
    for (unsigned seed : {4u, 5u, 6u}) Compare<false>(side, seed);
  }
}

}  // namespace
}  // namespace gaitlift::reconstruct::model
