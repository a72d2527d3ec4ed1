// The edge-on start: a leg walking straight at the camera, seen along its
// plane, has up to four poses per frame that fit the image exactly; the
// choice along the sequence must give back the walk's own angles, knees
// bent backwards, through the frames where the thigh's two depths meet.
#include "edge_on_legs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace gaitlift::reconstruct {
namespace {

constexpr double kThighM = 0.45, kShankM = 0.43, kFps = 60.0;

struct Walk {
  std::vector<EdgeOnLegFrame> frames;
  std::vector<std::array<double, 2>> angles;  // Thigh angle, knee flexion.
};

// One leg of a walk towards a camera at (0, 1, 0) looking along +z (world y
// up): the thigh swings +-0.35 rad about 0.05, the knee bends 0.1-1.1 rad,
// one gait cycle in 1.1 s, at 1.3 m/s; `ray_noise` perturbs the rays.
Walk WalkTowards(int n, double ray_noise = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, ray_noise);
  const Eigen::Vector3d centre(0.0, 1.0, 0.0);
  Walk w;
  for (int f = 0; f < n; ++f) {
    const double t = f / kFps, phase = 2 * M_PI * t / 1.1;
    const double alpha = 0.05 + 0.35 * std::sin(phase), beta = 0.6 + 0.5 * std::sin(phase + 1.2);
    EdgeOnLegFrame fr;
    fr.hip_m = Eigen::Vector3d(0.08, 0.92, 6.0 - 1.3 * t);
    fr.fwd = Eigen::Vector3d(0.0, 0.0, -1.0);
    fr.down = Eigen::Vector3d(0.0, -1.0, 0.0);
    const Eigen::Vector3d knee = fr.hip_m + kThighM * (std::cos(alpha) * fr.down + std::sin(alpha) * fr.fwd);
    const Eigen::Vector3d ankle = knee + kShankM * (std::cos(alpha - beta) * fr.down + std::sin(alpha - beta) * fr.fwd);
    auto ray = [&](const Eigen::Vector3d& p) {
      Eigen::Vector3d d = (p - centre).normalized();
      return (d + Eigen::Vector3d(noise(rng), noise(rng), 0.0)).normalized();
    };
    fr.knee_ray = ray(knee);
    fr.ankle_ray = ray(ankle);
    w.frames.push_back(fr);
    w.angles.push_back({alpha, beta});
  }
  return w;
}

EdgeOnLegOptions Options() {
  EdgeOnLegOptions o;
  o.thigh_m = kThighM;
  o.shank_m = kShankM;
  o.frame_dt_s = 1.0 / kFps;
  return o;
}

TEST(EdgeOnLegs, ExactRaysGiveTheWalkBackThroughTwoCycles) {
  const Walk w = WalkTowards(132);
  const auto got =
      ChooseEdgeOnLegAngles(w.frames, Eigen::Vector3d(0.0, 1.0, 0.0), Options(), std::nullopt, std::nullopt);
  ASSERT_EQ(got.size(), w.angles.size());
  for (size_t f = 0; f < got.size(); ++f) {
    EXPECT_NEAR(got[f][0], w.angles[f][0], 1e-3) << "frame " << f;
    EXPECT_NEAR(got[f][1], w.angles[f][1], 1e-3) << "frame " << f;
  }
}

TEST(EdgeOnLegs, NoisyRaysKeepTheKneesBentBackwards) {
  // 1 px at a 1000 px focal length. Which of the two thigh branches a noisy
  // run takes is not asserted: alone, one leg cannot tell (the solve and the
  // other leg decide); the knee's direction it can.
  for (unsigned seed : {1u, 7u, 11u}) {
    const Walk w = WalkTowards(132, 1e-3, seed);
    const auto got =
        ChooseEdgeOnLegAngles(w.frames, Eigen::Vector3d(0.0, 1.0, 0.0), Options(), std::nullopt, std::nullopt);
    for (size_t f = 0; f < got.size(); ++f) {
      EXPECT_GT(got[f][1], -0.15) << "seed " << seed << ", frame " << f << ": a knee bent forwards";
    }
  }
}

TEST(EdgeOnLegs, TheNeighboursAnglesChooseForOneFrame) {
  const Walk w = WalkTowards(30);
  const int f = 20;
  const std::vector<EdgeOnLegFrame> one = {w.frames[f]};
  const auto got =
      ChooseEdgeOnLegAngles(one, Eigen::Vector3d(0.0, 1.0, 0.0), Options(), w.angles[f - 1], w.angles[f + 1]);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NEAR(got[0][0], w.angles[f][0], 1e-3);
  EXPECT_NEAR(got[0][1], w.angles[f][1], 1e-3);
}

TEST(EdgeOnLegs, RaysBehindTheCameraGiveABentKneeUnderTheHip) {
  // Straight back (both depths behind the camera), and back and up (the ray
  // misses the spheres, its nearest point behind the camera).
  for (const Eigen::Vector3d& ray : {Eigen::Vector3d(0.0, 0.0, -1.0), Eigen::Vector3d(0.0, 0.6, -0.8)}) {
    Walk w = WalkTowards(3);
    for (auto& fr : w.frames) fr.knee_ray = fr.ankle_ray = ray;
    const auto got =
        ChooseEdgeOnLegAngles(w.frames, Eigen::Vector3d(0.0, 1.0, 0.0), Options(), std::nullopt, std::nullopt);
    for (const auto& a : got) {
      EXPECT_DOUBLE_EQ(a[0], 0.0) << ray.transpose();
      EXPECT_GT(a[1], 0.0) << ray.transpose();
    }
  }
}

}  // namespace
}  // namespace gaitlift::reconstruct
