#include "gaitlift/reconstruct/metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace gaitlift::reconstruct {
namespace {

JointTrajectories3d Walk(size_t n) {
  JointTrajectories3d t;
  t.Resize(n);
  for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kRHip, Joint::kRKnee, Joint::kRAnkle}) {
    t.has_joint[JointIndex(j)] = true;
  }
  for (size_t f = 0; f < n; ++f) {
    t.frames[f] = static_cast<long long>(f);
    const double x = 0.05 * static_cast<double>(f);
    t.at(f, Joint::kLHip) = {x, 0.9, 0.1};
    t.at(f, Joint::kRHip) = {x, 0.9, -0.1};
    t.at(f, Joint::kLKnee) = {x + 0.1, 0.5, 0.1};
    t.at(f, Joint::kRKnee) = {x - 0.1, 0.5, -0.1};
    t.at(f, Joint::kLAnkle) = {x + 0.1, 0.1, 0.1};
    t.at(f, Joint::kRAnkle) = {x - 0.2, 0.1, -0.1};
  }
  return t;
}

TEST(Metrics, ConstantOffsetIsMpjpeButNotRootRelativeOrProcrustes) {
  const JointTrajectories3d truth = Walk(10);
  JointTrajectories3d est = truth;
  for (auto& row : est.positions) {
    for (auto& p : row) p += Eigen::Vector3d(0.03, 0.04, 0.0);  // 50 mm
  }
  auto r = Evaluate(truth, est);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_NEAR(r->overall.mpjpe_mm, 50.0, 1e-9);
  EXPECT_NEAR(r->overall.root_relative_mm, 0.0, 1e-9);
  EXPECT_NEAR(r->overall.pa_mpjpe_mm, 0.0, 1e-6);
  EXPECT_EQ(r->overall.count, 60u);
}

TEST(Metrics, ProcrustesRemovesRotationAndScale) {
  const JointTrajectories3d truth = Walk(5);
  JointTrajectories3d est = truth;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& row : est.positions) {
    for (auto& p : row) p = 2.0 * R * p + Eigen::Vector3d(1, 2, 3);
  }
  auto r = Evaluate(truth, est);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->overall.mpjpe_mm, 100.0);
  EXPECT_NEAR(r->overall.pa_mpjpe_mm, 0.0, 1e-6);
}

TEST(Metrics, WorldAlignmentIsOneRigidMotionForTheWholeSequence) {
  const JointTrajectories3d truth = Walk(20);
  JointTrajectories3d est = truth;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& row : est.positions) {
    for (auto& p : row) p = R * p + Eigen::Vector3d(0.5, 0, -1);
  }
  auto r = Evaluate(truth, est);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->overall.mpjpe_mm, 100.0);
  EXPECT_NEAR(r->overall.wa_mpjpe_mm, 0.0, 1e-6);
  // A depth error that changes from frame to frame is not one rigid motion,
  // and no scale is taken out: WA-MPJPE keeps it, PA-MPJPE does not.
  JointTrajectories3d drift = truth;
  for (size_t f = 0; f < drift.num_frames(); ++f) {
    for (auto& p : drift.positions[f]) p *= 1.0 + 0.01 * static_cast<double>(f % 2);
  }
  auto d = Evaluate(truth, drift);
  ASSERT_TRUE(d.ok());
  EXPECT_GT(d->overall.wa_mpjpe_mm, 1.0);
  EXPECT_NEAR(d->overall.pa_mpjpe_mm, 0.0, 1e-6);
}

TEST(Metrics, CountsMissingAndUsesCommonFramesOnly) {
  const JointTrajectories3d truth = Walk(10);
  JointTrajectories3d est = Walk(12);
  for (auto& f : est.frames) f += 5;  // frames 5..16: 5 common
  est.at(0, Joint::kLKnee).setConstant(kNaN);
  auto r = Evaluate(truth, est);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames_common, 5u);
  EXPECT_EQ(r->missing_in_estimate, 1u);
  EXPECT_EQ(r->overall.count, 29u);
}

TEST(Metrics, NoCommonFramesIsAnError) {
  JointTrajectories3d est = Walk(3);
  for (auto& f : est.frames) f += 100;
  EXPECT_FALSE(Evaluate(Walk(3), est).ok());
}

}  // namespace
}  // namespace gaitlift::reconstruct
