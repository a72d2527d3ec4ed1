// The narrow-Jacobian leg observation cost agrees with Ceres's autodiff over
// all parameters: same residuals, same Jacobian blocks (to rounding).
#include "cost_functions/leg_observation_cost.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cost_function_compare.h"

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
  LegPoints o{&cam, Blend(0.3, 0.7), side, 1.0, 9.0, {}, {}, 0.6};  // Partly alone: the sway moves the tilt.
  for (int k = 0; k < kNumLegPoints; ++k) {
    o.seen[k] = k != 1;  // The knee unseen: its residuals are zero in both.
    o.uv[2 * k] = 320 + 40 * u(rng);
    o.uv[2 * k + 1] = 240 + 40 * u(rng);
  }
  std::vector<double> mid = {0.2 * u(rng), 0.9 + 0.1 * u(rng), 0.3 * u(rng), 0.1 * u(rng), 0.05 * u(rng)};
  std::vector<double> leg = {0.4 * u(rng), 0.6 + 0.3 * u(rng)}, toe = {1.2 + 0.2 * u(rng)}, heel = {-0.6};
  std::vector<double> wa(kNumWindow), wb(kNumWindow),
      glob = {0.09, 0.86, 0.5, 0.14, 0.07, 0.035, 0.1, 0.15, 0.2, 0.15, 0.3, -0.1, 0.04, 0.05, 0.06};
  static_assert(kNumGlobals == 15, "give the new global a test value");
  for (int i = 0; i < kNumWindow; ++i) {
    wa[i] = 0.2 * u(rng);
    wb[i] = 0.2 * u(rng);
  }
  wa[kHeading] += 1.2;
  wb[kHeading] += 1.3;

  std::vector<const double*> params = {mid.data(), leg.data()};
  if (kFeet) params.insert(params.end(), {toe.data(), heel.data()});
  params.insert(params.end(), {wa.data(), wb.data(), glob.data()});

  using Auto = std::conditional_t<
      kFeet, ceres::AutoDiffCostFunction<LegObservations<true>, LegObservations<true>::kResiduals, kNumMid, 2, 1, 1,
                                         kNumWindow, kNumWindow, kNumGlobals>,
      ceres::AutoDiffCostFunction<LegObservations<false>, LegObservations<false>::kResiduals, kNumMid, 2, kNumWindow,
                                  kNumWindow, kNumGlobals>>;
  const Auto reference(new LegObservations<kFeet>(o));
  const LegObservationCost<kFeet> narrow(o);
  ExpectSameAsReference(reference, narrow, params);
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
