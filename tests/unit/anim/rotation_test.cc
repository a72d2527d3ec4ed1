#include "gaitlift/anim/rotation.h"

#include <gtest/gtest.h>

#include <random>

namespace gaitlift::anim {
namespace {

TEST(Euler, RoundTripsEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-179.0, 179.0);
  for (const char* name : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    EulerOrder order;
    ASSERT_TRUE(EulerOrder::Parse(name, &order));
    EXPECT_EQ(order.Name(), name);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d a(u(rng), 0.48 * u(rng), u(rng));
      const Eigen::Matrix3d R = MatrixFromEulerDeg(order, a);
      const Eigen::Vector3d b = EulerDegFromMatrix(order, R, a);
      EXPECT_LT((MatrixFromEulerDeg(order, b) - R).cwiseAbs().maxCoeff(), 1e-9) << name;
      EXPECT_LT((b - a).cwiseAbs().maxCoeff(), 1e-6) << name;  // Nearest to previous: the same angles.
    }
  }
}

TEST(Euler, StaysContinuousAcross180) {
  EulerOrder order;
  ASSERT_TRUE(EulerOrder::Parse("ZXY", &order));
  const Eigen::Vector3d prev(179.0, 10.0, -20.0);
  const Eigen::Matrix3d R = MatrixFromEulerDeg(order, Eigen::Vector3d(181.0, 10.0, -20.0));
  const Eigen::Vector3d b = EulerDegFromMatrix(order, R, prev);
  EXPECT_NEAR(b[0], 181.0, 1e-9);
}

TEST(Euler, GimbalLockStillReproducesTheRotation) {
  EulerOrder order;
  ASSERT_TRUE(EulerOrder::Parse("XYZ", &order));
  const Eigen::Matrix3d R = MatrixFromEulerDeg(order, Eigen::Vector3d(30, 90, 10));
  const Eigen::Vector3d b = EulerDegFromMatrix(order, R, Eigen::Vector3d(30, 89, 0));
  EXPECT_LT((MatrixFromEulerDeg(order, b) - R).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Quaternion, QAndMinusQAreTheSameRotation) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Quaterniond m(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT(RotationAngleBetween(q, m), 1e-12);
  const Eigen::Quaterniond r = q * Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(RotationAngleBetween(q, r), 0.01, 1e-12);
}

}  // namespace
}  // namespace gaitlift::anim
