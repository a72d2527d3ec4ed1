// The robust solver on real walking (CMU and Bandai-Namco mocap through synth): accuracy
// against the truth, scale from the floor, normalised output, filled flags.
#include "gaitlift/reconstruct/leg_reconstructor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <utility>
#include <vector>

#include "gaitlift/core/units.h"
#include "gaitlift/reconstruct/metrics.h"
#include "gaitlift/reconstruct/quality.h"
#include "gaitlift/reconstruct/reference_minimiser.h"
#include "gaitlift/synth/mocap_joints.h"
#include "gaitlift/synth/synth.h"
#include "robust_solver.h"
#include "test_data.h"

namespace gaitlift::reconstruct {
namespace {

struct Scene {
  JointTrajectories3d truth;
  camera::CameraModel camera;
  Tracks2d tracks;
  double thigh = 0, shank = 0;
};

double MeanLength(const JointTrajectories3d& t, Joint a, Joint b) {
  double s = 0;
  for (size_t f = 0; f < t.num_frames(); ++f) s += (t.at(f, a) - t.at(f, b)).norm();
  return s / static_cast<double>(t.num_frames());
}

Scene MakeScene(const std::string& clip, double noise_px, synth::CameraPlacement place, double dropout = 0,
                double outliers = 0, bool keep_offscreen = true) {
  Scene s;
  auto doc = io::bvh::ReadBvh(test::DataFile("mocap/" + clip));
  EXPECT_TRUE(doc.ok());
  synth::MocapReport mr;
  s.truth = *synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  s.camera = synth::PlaceCamera(camera::PaperCamera(), s.truth, place);
  synth::SynthOptions so;
  so.noise_px = noise_px;
  so.seed = 11;
  so.keep_offscreen = keep_offscreen;
  so.dropout = dropout;
  so.outlier_fraction = outliers;
  synth::SynthReport sr;
  s.tracks = *synth::SynthesiseTracks(s.truth, s.camera, so, &sr);
  s.thigh = 0.5 * (MeanLength(s.truth, Joint::kLHip, Joint::kLKnee) + MeanLength(s.truth, Joint::kRHip, Joint::kRKnee));
  s.shank = 0.5 * (MeanLength(s.truth, Joint::kLKnee, Joint::kLAnkle) +
                   MeanLength(s.truth, Joint::kRKnee, Joint::kRAnkle));
  return s;
}

Scene MakeScene(const std::string& clip, double noise_px, double yaw_deg, double dropout = 0, double outliers = 0,
                bool keep_offscreen = true) {
  synth::CameraPlacement place;
  place.yaw_deg = yaw_deg;
  return MakeScene(clip, noise_px, place, dropout, outliers, keep_offscreen);
}

// Solves the scene with its true limb lengths given.
StatusOr<JointTrajectories3d> SolveKnown(const Scene& s, ReconstructionReport* report,
                                         LegReconstructorOptions o = LegReconstructorOptions()) {
  o.thigh_m = s.thigh;
  o.shank_m = s.shank;
  return ReconstructLegs(s.tracks, s.camera, o, report);
}

TEST(RobustSolver, SideAndObliqueViewsAt1pxWithin30mm) {
  for (double yaw : {90.0, 60.0}) {
    const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, yaw);
    ReconstructionReport report;
    auto est = SolveKnown(s, &report);
    ASSERT_TRUE(est.ok()) << est.status().message();
    EXPECT_NE(report.termination, ReconstructionReport::Termination::kFailure);
    auto e = Evaluate(s.truth, *est);
    ASSERT_TRUE(e.ok());
    EXPECT_LT(e->overall.mpjpe_mm, 30.0) << "yaw " << yaw;
    EXPECT_LT(e->overall.pa_mpjpe_mm, 25.0) << "yaw " << yaw;
    EXPECT_LT(report.rms_reprojection_error_px, 2.0);
    EXPECT_NEAR(report.thigh_m, s.thigh, 1e-9);  // Given lengths stay fixed.
  }
}

// The own minimiser (the default) and Ceres's, the reference, stop at the
// same optimum of the same problem: every joint within 1 mm. Measured on
// the six walking clips at 1 px (side, 60 deg, other side, two noise
// draws; 2 px; drops + mistracks; in image): MPJPE within -0.04 / +0.17 mm
// in 72 cases, 1.5x faster in all.
TEST(RobustSolver, OwnMinimiserStopsAtCeresOptimum) {
  UseReferenceMinimiser(CeresMinimiser());
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 60.0, 0.05, 0.02);
  LegReconstructorOptions o;
  ReconstructionReport own_report, ceres_report;
  auto own = SolveKnown(s, &own_report, o);
  o.ceres_minimiser = true;
  auto ref = SolveKnown(s, &ceres_report, o);
  ASSERT_TRUE(own.ok() && ref.ok());
  EXPECT_EQ(own_report.termination, ReconstructionReport::Termination::kConverged) << own_report.message;
  double worst = 0;
  for (size_t f = 0; f < own->num_frames(); ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (own->has_joint[j]) worst = std::max(worst, (own->positions[f][j] - ref->positions[f][j]).norm());
    }
  }
  // This 120 fps walk is solved at 30 fps, then at its full rate, each
  // stopping at a relative cost change of 1e-4, the full rate also at a full
  // Gauss-Newton step gaining under 1e-2, which Ceres does not have
  // (docs/benchmarks.md "Stopping at a Newton step"). The legs' splay
  // (a sequence-wide angle the data hold loosely) leaves them up to ~5 mm
  // apart (the walk's MPJPE is ~20 mm).
  EXPECT_LT(worst, 6e-3) << "m";
  // The same objective value to 0.05 % (measured 1854.08 / 1853.59), and the
  // reprojection over every observation, inlying or not, to 0.01 px: the
  // RMS over the inliers alone moves by 0.006 px when one point at the
  // outlier threshold falls on the other side of it.
  EXPECT_NEAR(own_report.final_cost, ceres_report.final_cost, 5e-4 * ceres_report.final_cost);
  EXPECT_NEAR(own_report.quality.rms_all_px, ceres_report.quality.rms_all_px, 0.01);
  EXPECT_LE(std::abs(static_cast<long>(own_report.outliers) - static_cast<long>(ceres_report.outliers)), 1);
}

// Feet do not skate: where the true ankle stands (the lower ankle, moving
// under 0.3 m/s), the estimated one moves little. Measured at 1 px on the
// SFU walk: 0.10 m/s with the stance prior, 0.19 m/s without (truth 0.05); on this one 0.11.
TEST(RobustSolver, StanceAnklesStayPut) {
  const Scene s = MakeScene("cmu_ccrig_007_04.bvh", 1.0, 90.0);
  ReconstructionReport report;
  auto est = SolveKnown(s, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  ASSERT_EQ(est->num_frames(), s.truth.num_frames());
  double sum = 0;
  int count = 0;
  auto speed = [](const JointTrajectories3d& t, size_t f, Joint j) {
    const Eigen::Vector3d d = t.at(f + 1, j) - t.at(f, j);
    return std::hypot(d.x(), d.z()) / (t.times_s[f + 1] - t.times_s[f]);
  };
  for (size_t f = 0; f + 1 < s.truth.num_frames(); ++f) {
    for (auto [a, b] : {std::pair{Joint::kLAnkle, Joint::kRAnkle}, std::pair{Joint::kRAnkle, Joint::kLAnkle}}) {
      if (s.truth.at(f, a).y() > s.truth.at(f, b).y() || speed(s.truth, f, a) > 0.3) continue;
      sum += speed(*est, f, a);
      ++count;
    }
  }
  ASSERT_GT(count, 100);
  EXPECT_LT(sum / count, 0.13) << count << " stance frames";
}

// A real 640x480 camera 5 m away sees 3.5 m of an 8 m walk: the subject
// walks in and out of the image. Frames where it is not seen at all are left
// out, and so are those at either end with less than two thirds of the legs'
// points seen (entering and leaving the image); a leg partly out of view in
// between takes its angles from a gait cycle away.
TEST(RobustSolver, SubjectWalkingThroughTheImage) {
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 90.0, 0, 0, /*keep_offscreen=*/false);
  ReconstructionReport report;
  auto est = SolveKnown(s, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  std::vector<int> seen(s.tracks.num_frames(), 0);
  for (size_t f = 0; f < s.tracks.num_frames(); ++f) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      for (Joint j : {lj.hip, lj.knee, lj.ankle}) seen[f] += s.tracks.points[f][JointIndex(j)].valid() ? 1 : 0;
    }
  }
  const auto first = std::find_if(seen.begin(), seen.end(), [](int n) { return n >= 4; }) - seen.begin();
  const auto last = seen.rend() - std::find_if(seen.rbegin(), seen.rend(), [](int n) { return n >= 4; }) - 1;
  ASSERT_LT(first, last);
  // The case this test is about: frames partly seen at the ends, and within.
  EXPECT_GT(std::count_if(seen.begin(), seen.begin() + first, [](int n) { return n > 0; }), 5);
  EXPECT_GT(std::count_if(seen.begin() + first, seen.begin() + last, [](int n) { return n > 0 && n < 6; }), 10);
  EXPECT_EQ(est->frames.front(), s.tracks.frames[first]);
  EXPECT_EQ(est->frames.back(), s.tracks.frames[last]);
  EXPECT_GT(report.filled, 20u);
  auto e = Evaluate(s.truth, *est);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(e->overall.mpjpe_mm, 22.0);
}

// The walker out of the image for a while (walked out and back): a gap of a
// second or more with nothing seen ends a stretch; the longest stretch in view
// is solved and the rest left out, where bridging the gap from the priors
// guessed a second of walking and bent the frames either side of it. A
// shorter gap (a detector missing the person) is bridged.
TEST(RobustSolver, AWalkerOutOfViewForASecondIsSolvedInTheLongestStretchInView) {
  Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 90.0);
  const size_t n = s.tracks.num_frames();
  const double fps = (n - 1) / (s.tracks.times_s.back() - s.tracks.times_s.front());
  auto blank = [&](Tracks2d* t, size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) t->points[f].fill(Observation2d());
  };
  {
    // Out of view for 1.2 s after the first fifth: the part after is longer.
    const size_t begin = n / 5, end = begin + static_cast<size_t>(1.2 * fps);
    ASSERT_GT(n - end, begin + 10);
    Scene gap = s;
    blank(&gap.tracks, begin, end);
    ReconstructionReport report;
    auto est = SolveKnown(gap, &report);
    ASSERT_TRUE(est.ok()) << est.status().message();
    EXPECT_EQ(est->frames.front(), gap.tracks.frames[end]);
    EXPECT_EQ(est->frames.back(), gap.tracks.frames.back());
    bool said = false;
    for (const std::string& w : report.warnings) said |= w.find("out of view") != std::string::npos;
    EXPECT_TRUE(said);
    auto e = Evaluate(s.truth, *est);
    ASSERT_TRUE(e.ok());
    EXPECT_LT(e->overall.mpjpe_mm, 30.0);
  }
  {
    // A 0.4 s gap: every frame solved, the gap's filled.
    const size_t begin = n / 3, end = begin + static_cast<size_t>(0.4 * fps);
    Scene gap = s;
    blank(&gap.tracks, begin, end);
    ReconstructionReport report;
    auto est = SolveKnown(gap, &report);
    ASSERT_TRUE(est.ok()) << est.status().message();
    EXPECT_EQ(est->num_frames(), n);
  }
}

// Of the stretches in view, the one solved must see each leg's hip, knee and
// ankle somewhere: the longest of those that do (a placement seeing the feet
// only before the walker left the image had its ankles made up from the
// priors after, 333 mm off, and passed as a walker); none that does is bad
// input, as a joint never seen at all is.
TEST(RobustSolver, TheStretchSolvedSeesEveryLegJoint) {
  Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 90.0);
  const size_t n = s.tracks.num_frames();
  const double fps = (n - 1) / (s.tracks.times_s.back() - s.tracks.times_s.front());
  const size_t begin = n / 5, end = begin + static_cast<size_t>(1.2 * fps);
  ASSERT_GT(n - end, begin + 10);
  Scene gap = s;
  for (size_t f = begin; f < end; ++f) gap.tracks.points[f].fill(Observation2d());
  for (size_t f = end; f < n; ++f) {
    for (Joint j : {Joint::kLAnkle, Joint::kLToe, Joint::kLHeel}) gap.tracks.points[f][JointIndex(j)] = Observation2d();
  }
  ReconstructionReport report;
  auto est = SolveKnown(gap, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  EXPECT_EQ(est->frames.front(), gap.tracks.frames.front());
  EXPECT_LE(est->frames.back(), gap.tracks.frames[begin - 1]);
  bool said = false;
  for (const std::string& w : report.warnings)
    said |= w.find("with each leg's hip, knee and ankle seen") != std::string::npos;
  EXPECT_TRUE(said);
  // The right knee gone from the first stretch too: neither can be solved.
  for (size_t f = 0; f < begin; ++f) gap.tracks.points[f][JointIndex(Joint::kRKnee)] = Observation2d();
  auto none = SolveKnown(gap, &report);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("no point in frames"), std::string::npos) << none.status().message();
}

// Legs leaving the image change which points are seen, and the box of the
// points left moves by a leg's length: not another person. A jump of every
// point is.
TEST(SubjectStretches, LegsPassingTheImagesEdgeAreOnePersonAndAJumpIsAnother) {
  const size_t n = 60;
  std::vector<std::array<Eigen::Vector2d, kNumJoints>> pixels(n);
  std::vector<double> times(n);
  auto place = [&](size_t f, double x, bool hips, bool ankles) {
    pixels[f].fill(Eigen::Vector2d(kNaN, kNaN));
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      const double dx = side == Side::kLeft ? 0.0 : 8.0;
      if (hips) pixels[f][JointIndex(lj.hip)] = Eigen::Vector2d(x + dx, 200);
      pixels[f][JointIndex(lj.knee)] = Eigen::Vector2d(x + dx + 5, 260);
      if (ankles) pixels[f][JointIndex(lj.ankle)] = Eigen::Vector2d(x + dx, 320);
    }
  };
  for (size_t f = 0; f < n; ++f) {
    times[f] = static_cast<double>(f) / 30.0;
    place(f, 100 + 3.0 * f, /*hips=*/f < 30, /*ankles=*/f >= 30);  // 90 px/s, the hips then the ankles out of view.
  }
  EXPECT_EQ(SubjectStretches(pixels, times).size(), 1u);
  for (size_t f = 30; f < n; ++f) place(f, 400 + 3.0 * f, true, true);  // Someone else, 300 px on.
  const auto two = SubjectStretches(pixels, times);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].begin, 30u);
}

// The pelvis's left, horizontal unit vector.
Eigen::Vector3d PelvisLeft(const JointTrajectories3d& t, size_t f) {
  Eigen::Vector3d left = t.at(f, Joint::kLHip) - t.at(f, Joint::kRHip);
  left.y() = 0;
  return left.normalized();
}

// Knee flexion (degrees, positive backwards) of one leg in the sagittal
// plane the hips define.
double KneeFlexionDeg(const JointTrajectories3d& t, size_t f, Side side) {
  const LegJoints lj = LegOf(side);
  const Eigen::Vector3d fwd = PelvisLeft(t, f).cross(Eigen::Vector3d::UnitY());
  auto angle = [&](const Eigen::Vector3d& v) { return std::atan2(v.dot(fwd), -v.y()); };
  const double thigh = angle(t.at(f, lj.knee) - t.at(f, lj.hip)), shank = angle(t.at(f, lj.ankle) - t.at(f, lj.knee));
  return RadToDeg(std::remainder(thigh - shank, 2 * M_PI));
}

// The walk turns left and ends walking away from the camera: seen from
// behind, the leg planes are edge-on, a knee's forward and backward bends
// look alike and the knees say nothing about which way the body faces (the
// hips' left-right order does). Measured at 1 px, 60 deg: 82 mm here (56 mm
// with seed 7, a knee bent 37 deg forwards) before the facing from the hips,
// the knee unbending and the thigh-sum prior; 40 mm (29 mm) after; 24 mm
// (22 mm) with the foot-angle prior and the cycle links where seen edge-on.
TEST(RobustSolver, WalkingAwayFromTheCameraKeepsKneesBendingBackwards) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_2_walk-turn-left_normal_001.bvh");
  const Scene s = MakeScene("bandai_2_walk-turn-left_normal_001.bvh", 1.0, 60.0);
  ReconstructionReport report;
  auto est = SolveKnown(s, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  ASSERT_EQ(est->num_frames(), s.truth.num_frames());
  double worst = 0;
  for (size_t f = 0; f < est->num_frames(); ++f) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (KneeFlexionDeg(s.truth, f, side) < 0) continue;  // The truth itself hyperextends here.
      worst = std::min(worst, KneeFlexionDeg(*est, f, side));
    }
  }
  EXPECT_GT(worst, -12.0);
  auto e = Evaluate(s.truth, *est);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(e->overall.mpjpe_mm, 30.0);
}

// The angle between the shank (knee to ankle) and the foot (ankle to toe).
double FootToShankDeg(const JointTrajectories3d& t, size_t f, Side side) {
  const LegJoints lj = LegOf(side);
  const Eigen::Vector3d shank = t.at(f, lj.ankle) - t.at(f, lj.knee), foot = t.at(f, lj.toe) - t.at(f, lj.ankle);
  return RadToDeg(std::acos(std::clamp(shank.normalized().dot(foot.normalized()), -1.0, 1.0)));
}

// Walking away, a foot seen edge-on can take its mirror image about the view
// ray (the toe 0.2 m off). The cycle links where the leg is seen edge-on keep
// it near its angle one gait cycle away. Worst foot-angle error here: 55 deg
// with neither them nor the foot prior (the scene has the mirror to avoid),
// 19 with the cycle links alone, 20 with both (the foot prior alone: 61).
TEST(RobustSolver, WalkingAwayFromTheCameraKeepsTheFeetPointingForwards) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_2_walk-turn-left_normal_001.bvh");
  const Scene s = MakeScene("bandai_2_walk-turn-left_normal_001.bvh", 1.0, 60.0);
  struct Case {
    double foot_deg, cycle_deg, below_deg, above_deg;
  };
  for (const Case& c : {Case{0, 0, 180, 40}, Case{0, 7, 25, 0}, Case{10, 7, 25, 0}}) {
    LegReconstructorOptions o;
    o.foot_angle_sigma_deg = c.foot_deg;
    o.cycle_sigma_deg = c.cycle_deg;
    ReconstructionReport report;
    auto est = SolveKnown(s, &report, o);
    ASSERT_TRUE(est.ok()) << est.status().message();
    double worst = 0;
    for (size_t f = 0; f < est->num_frames(); ++f) {
      for (Side side : {Side::kLeft, Side::kRight}) {
        worst = std::max(worst, std::abs(FootToShankDeg(*est, f, side) - FootToShankDeg(s.truth, f, side)));
      }
    }
    EXPECT_LT(worst, c.below_deg) << "foot prior " << c.foot_deg << ", cycle " << c.cycle_deg;
    EXPECT_GT(worst, c.above_deg) << "foot prior " << c.foot_deg << ", cycle " << c.cycle_deg;
  }
}

// Seen from 30 deg off head-on nearly every frame is edge-on; there the foot
// prior (near its median angle to the shank) is what keeps the joints in
// place: MPJPE 31.7 mm without it, 28.9 with it, the toes' floor prior off.
// With that on as well (the default) the walk comes to 15.3 mm (16.2
// without the foot prior).
TEST(RobustSolver, NearlyHeadOnTheFootPriorKeepsTheLegsInPlace) {
  // Measured on the SFU walk (on the CMU walks the prior neither helps nor hurts: +-1 mm).
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/sfu_nus_0005_Walking001.bvh");
  const Scene s = MakeScene("sfu_nus_0005_Walking001.bvh", 1.0, 30.0);
  // [0] without the foot prior, [1] with it, both with the toes' floor prior
  // off; [2] the defaults.
  double mpjpe_mm[3];
  for (int k : {0, 1, 2}) {
    LegReconstructorOptions o;
    if (k < 2) o.toe_floor_sigma_m = 0;
    if (k == 0) o.foot_angle_sigma_deg = 0;
    ReconstructionReport report;
    auto est = SolveKnown(s, &report, o);
    ASSERT_TRUE(est.ok()) << est.status().message();
    auto e = Evaluate(s.truth, *est);
    ASSERT_TRUE(e.ok());
    mpjpe_mm[k] = e->overall.mpjpe_mm;
  }
  EXPECT_LT(mpjpe_mm[2], 20.0);
  EXPECT_LT(mpjpe_mm[1], 30.0);
  EXPECT_GT(mpjpe_mm[0] - mpjpe_mm[1], 2.0) << mpjpe_mm[0] << " without the prior, " << mpjpe_mm[1] << " with it";
}

// Solves the scene twice: [0] with `off` applied to the default options (a
// prior turned off), [1] with the defaults; each fit's `measure` and MPJPE.
// Call through ASSERT_NO_FATAL_FAILURE.
void SolveWithoutAndWith(const Scene& s, const std::function<void(LegReconstructorOptions*)>& off,
                         const std::function<double(const JointTrajectories3d&)>& measure, double (&measured)[2],
                         double (&mpjpe_mm)[2]) {
  for (int with : {0, 1}) {
    LegReconstructorOptions o;
    if (!with) off(&o);
    ReconstructionReport report;
    auto est = SolveKnown(s, &report, o);
    ASSERT_TRUE(est.ok()) << est.status().message();
    measured[with] = measure(*est);
    auto e = Evaluate(s.truth, *est);
    ASSERT_TRUE(e.ok());
    mpjpe_mm[with] = e->overall.mpjpe_mm;
  }
}

// The ankles' separation along the pelvis's left axis (the step width), metres.
double StepWidth(const JointTrajectories3d& t, size_t f) {
  return (t.at(f, Joint::kLAnkle) - t.at(f, Joint::kRAnkle)).dot(PelvisLeft(t, f));
}

// Seen side on, the step width is the depth between the feet, weakly seen;
// holding the legs' mean tilt (the stance width) closer than each leg's own
// tilt keeps it: on the straight Bandai walk RMS error 37.1 mm with the legs'
// own priors alone, 34.8 with the stance-width prior (45.0 -> 40.5 before the
// pendulum and the feet's weight).
TEST(RobustSolver, TheStanceWidthPriorKeepsTheStepWidth) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_1_walk_normal_001.bvh");
  const Scene s = MakeScene("bandai_1_walk_normal_001.bvh", 1.0, 90.0);
  double width_rms_mm[2], mpjpe_mm[2];
  const auto width_rms = [&](const JointTrajectories3d& est) {
    double sum2 = 0;
    for (size_t f = 0; f < est.num_frames(); ++f) sum2 += std::pow(StepWidth(est, f) - StepWidth(s.truth, f), 2);
    return 1000 * std::sqrt(sum2 / static_cast<double>(est.num_frames()));
  };
  // Looser than the legs' own tilt priors: adds nothing.
  ASSERT_NO_FATAL_FAILURE(SolveWithoutAndWith(
      s, [](LegReconstructorOptions* o) { o->stance_width_deg = 10; }, width_rms, width_rms_mm, mpjpe_mm));
  EXPECT_GT(width_rms_mm[0] - width_rms_mm[1], 1.8) << width_rms_mm[0] << " mm without, " << width_rms_mm[1] << " with";
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0] + 0.2) << mpjpe_mm[0] << " mm without, " << mpjpe_mm[1] << " with";
}

// The legs' mean tilt from vertical over the walk (degrees, positive: the
// ankles outside the hips), from each hip-to-ankle line across the pelvis.
double MeanStanceTiltDeg(const JointTrajectories3d& t) {
  double sum = 0;
  for (size_t f = 0; f < t.num_frames(); ++f) {
    const Eigen::Vector3d left = PelvisLeft(t, f);
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      const Eigen::Vector3d v = t.at(f, lj.ankle) - t.at(f, lj.hip);
      sum += std::atan2((side == Side::kLeft ? 1.0 : -1.0) * v.dot(left), -v.y());
    }
  }
  return RadToDeg(sum / (2.0 * static_cast<double>(t.num_frames())));
}

// A turning walk stands wider than the tilt prior's mean (-3 degrees, from
// the straight walks): this one's legs average 2 degrees outwards. The
// walk's own stance, one angle found over the whole walk, brings the fit's
// nearer than the prior's mean alone does, and the joints with it.
TEST(RobustSolver, TheWalksOwnStanceIsFound) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_2_walk-turn-right_exhausted_001.bvh");
  const Scene s = MakeScene("bandai_2_walk-turn-right_exhausted_001.bvh", 1.0, 90.0);
  const double truth_deg = MeanStanceTiltDeg(s.truth);
  double error_deg[2], mpjpe_mm[2];
  ASSERT_NO_FATAL_FAILURE(SolveWithoutAndWith(
      s, [](LegReconstructorOptions* o) { o->walk_stance_deg = 0; },
      [&](const JointTrajectories3d& est) { return std::abs(MeanStanceTiltDeg(est) - truth_deg); }, error_deg,
      mpjpe_mm));
  EXPECT_GT(truth_deg, 1.0);
  EXPECT_LT(error_deg[1], error_deg[0] - 0.5) << error_deg[0] << " deg off without, " << error_deg[1] << " with";
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0]) << mpjpe_mm[0] << " mm without, " << mpjpe_mm[1] << " with";
}

// Seen side on, the two hips nearly overlap: a pelvis free to turn frame by
// frame takes up their pixel noise as yaw, and widens to make that cheap.
// Its turn held smooth (5 rad/s^2, 1 sigma, where the joints' is 60), the
// width stays nearer the skeleton's (2 px: 23 -> 16 mm off) and the joints no worse.
TEST(RobustSolver, ThePelvissTurnHeldSmoothKeepsItsWidth) {
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 2.0, 90.0);
  const double truth_m = (s.truth.at(0, Joint::kLHip) - s.truth.at(0, Joint::kRHip)).norm();
  double error_m[2], mpjpe_mm[2];
  ASSERT_NO_FATAL_FAILURE(SolveWithoutAndWith(
      s, [](LegReconstructorOptions* o) { o->pelvis_accel_rad_s2 = o->joint_accel_rad_s2; },
      [&](const JointTrajectories3d& est) {
        return std::abs((est.at(0, Joint::kLHip) - est.at(0, Joint::kRHip)).norm() - truth_m);
      },
      error_m, mpjpe_mm));
  EXPECT_LT(error_m[1], error_m[0] - 0.005) << error_m[0] << " m off without, " << error_m[1] << " with";
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0]) << mpjpe_mm[0] << " mm without, " << mpjpe_mm[1] << " with";
}

// The mid-hip's error across the pelvis (metres, RMS over the frames): seen
// side on, that is along the view rays.
double MidHipLateralRmsM(const JointTrajectories3d& truth, const JointTrajectories3d& est) {
  double sum2 = 0;
  for (size_t f = 0; f < est.num_frames(); ++f) {
    const Eigen::Vector3d t = 0.5 * (truth.at(f, Joint::kLHip) + truth.at(f, Joint::kRHip));
    const Eigen::Vector3d e = 0.5 * (est.at(f, Joint::kLHip) + est.at(f, Joint::kRHip));
    sum2 += std::pow((e - t).dot(PelvisLeft(truth, f)), 2);
  }
  return std::sqrt(sum2 / static_cast<double>(est.num_frames()));
}

// Side on: the clip solved without a prior (`off`) and with the defaults;
// with it the mid-hip's error across the pelvis is at least `margin_mm`
// (RMS) lower and the joints' MPJPE lower too. Call through
// ASSERT_NO_FATAL_FAILURE.
void ExpectTheSwayNearerWithThePrior(const std::string& clip, const std::function<void(LegReconstructorOptions*)>& off,
                                     double margin_mm) {
  const Scene s = MakeScene(clip, 1.0, 90.0);
  double lateral_mm[2], mpjpe_mm[2];
  ASSERT_NO_FATAL_FAILURE(SolveWithoutAndWith(
      s, off, [&](const JointTrajectories3d& est) { return 1000 * MidHipLateralRmsM(s.truth, est); }, lateral_mm,
      mpjpe_mm));
  EXPECT_LT(lateral_mm[1], lateral_mm[0] - margin_mm) << lateral_mm[0] << " mm without, " << lateral_mm[1] << " with";
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0]) << mpjpe_mm[0] << " mm without, " << mpjpe_mm[1] << " with";
}

// Seen side on, the pelvis's sway over the stance foot runs along the view
// rays and the images do not show it; the legs' tilts parting frame by
// frame over a stance foot (the stance leg further in) bring it, and the
// mid-hip's error across the pelvis falls (the straight Bandai walk: 23.1 ->
// 19.6 mm RMS, MPJPE 17.7 -> 16.4).
TEST(RobustSolver, TheStanceLegsTiltBringsThePelvissSway) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_1_walk_normal_001.bvh");
  ASSERT_NO_FATAL_FAILURE(ExpectTheSwayNearerWithThePrior(
      "bandai_1_walk_normal_001.bvh", [](LegReconstructorOptions* o) { o->stance_tilt_deg = 0; }, 1.0));
}

// The mid-hip swings over the stance foot as an inverted pendulum: its
// acceleration away from the foot is g / h times its offset. Held about that
// rather than about zero, the fit's sway follows the truth's along the view
// rays (side on, the masculine turn to the right: the mid-hip's error across the
// pelvis 22.5 -> 21.8 mm RMS, MPJPE 27.04 -> 26.98; before the legs parted
// frame by frame, 28.0 -> 25.5 and 30.4 -> 29.7).
TEST(RobustSolver, TheMidHipSwingsAsAPendulumOverTheStanceFoot) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_2_walk-turn-right_masculine_001.bvh");
  ASSERT_NO_FATAL_FAILURE(ExpectTheSwayNearerWithThePrior(
      "bandai_2_walk-turn-right_masculine_001.bvh", [](LegReconstructorOptions* o) { o->pendulum_legs = 0; }, 0.5));
}

// A foot out of view (here the left toe and heel hidden for a second, side
// on) keeps near its usual angle to the shank: held by its smoothness alone
// the toe drifted from where it was last seen (mean error over the hidden
// frames 40 mm, 22 with the prior; the worst, 85-98, at push-off, where a
// real foot leaves its usual angle).
TEST(RobustSolver, AFootOutOfViewKeepsItsAngleToTheShank) {
  Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 90.0);
  const size_t first = 40, last = 100;
  ASSERT_GT(s.tracks.num_frames(), last);
  for (size_t f = first; f < last; ++f) {
    for (Joint j : {Joint::kLToe, Joint::kLHeel}) s.tracks.points[f][JointIndex(j)] = Observation2d{};
  }
  double toe_mm[2], mpjpe_mm[2];
  ASSERT_NO_FATAL_FAILURE(SolveWithoutAndWith(
      s, [](LegReconstructorOptions* o) { o->foot_angle_sigma_deg = 0; },
      [&](const JointTrajectories3d& est) {
        double sum = 0;
        for (size_t f = first; f < last; ++f) sum += (est.at(f, Joint::kLToe) - s.truth.at(f, Joint::kLToe)).norm();
        return 1000 * sum / static_cast<double>(last - first);
      },
      toe_mm, mpjpe_mm));
  EXPECT_LT(toe_mm[1], toe_mm[0] - 10.0) << toe_mm[0] << " mm without, " << toe_mm[1] << " with";
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0] + 0.5) << mpjpe_mm[0] << " mm without, " << mpjpe_mm[1] << " with";
}

// Toes and heels seen in only the first few frames (too few to measure the
// foot's angle to the shank from; a detector that mostly misses the feet):
// they keep an assumed angle to the shank instead of turning free (toes 178
// mm off on average without the foot prior, 49 with; MPJPE 53 -> 22 mm).
TEST(RobustSolver, FeetSeenTooRarelyTakeAnAssumedAngleToTheShank) {
  Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 90.0);
  const size_t first = 6, n = s.tracks.num_frames();
  for (size_t f = first; f < n; ++f) {
    for (Joint j : {Joint::kLToe, Joint::kRToe, Joint::kLHeel, Joint::kRHeel}) {
      s.tracks.points[f][JointIndex(j)] = Observation2d{};
    }
  }
  double toe_mm[2], mpjpe_mm[2];
  ASSERT_NO_FATAL_FAILURE(SolveWithoutAndWith(
      s, [](LegReconstructorOptions* o) { o->foot_angle_sigma_deg = 0; },
      [&](const JointTrajectories3d& est) {
        double sum = 0;
        for (size_t f = first; f < n; ++f) {
          for (Joint j : {Joint::kLToe, Joint::kRToe}) sum += (est.at(f, j) - s.truth.at(f, j)).norm();
        }
        return 1000 * sum / static_cast<double>(2 * (n - first));
      },
      toe_mm, mpjpe_mm));
  EXPECT_LT(toe_mm[1], toe_mm[0] - 10.0) << toe_mm[0] << " mm without, " << toe_mm[1] << " with";
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0] + 0.5) << mpjpe_mm[0] << " mm without, " << mpjpe_mm[1] << " with";
}

// A camera 1.8 m up aimed level, the walk coming obliquely towards it: the
// feet are below the image in most frames. A knee whose ankle is not seen
// bends no more than a walker's (it folded to 155 degrees, the ankle near
// hip height).
TEST(RobustSolver, AKneeWhoseAnkleIsUnseenBendsAsAWalkersDoes) {
  synth::CameraPlacement place;
  place.yaw_deg = 150;
  place.camera_height_m = 1.8;
  place.distance_m = 6;
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, place, 0, 0, /*keep_offscreen=*/false);
  ReconstructionReport report;
  auto est = SolveKnown(s, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  size_t unseen = 0;
  double most_deg = 0;
  for (size_t k = 0; k < est->num_frames(); ++k) {
    const size_t f = static_cast<size_t>(std::find(s.tracks.frames.begin(), s.tracks.frames.end(), est->frames[k]) -
                                         s.tracks.frames.begin());
    ASSERT_LT(f, s.tracks.num_frames());
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      if (s.tracks.points[f][JointIndex(lj.ankle)].valid()) continue;
      ++unseen;
      const Eigen::Vector3d thigh = est->at(k, lj.hip) - est->at(k, lj.knee);
      const Eigen::Vector3d shank = est->at(k, lj.ankle) - est->at(k, lj.knee);
      most_deg = std::max(most_deg, 180.0 - RadToDeg(std::acos(thigh.normalized().dot(shank.normalized()))));
    }
  }
  EXPECT_GT(unseen, 100u);
  EXPECT_LT(most_deg, 85.0);
}

TEST(RobustSolver, DropoutsAreFilledAndFlaggedAndMistracksDoNotDerail) {
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 1.0, 90.0, 0.05, 0.02);
  ReconstructionReport report;
  auto est = SolveKnown(s, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  auto e = Evaluate(s.truth, *est);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(e->overall.mpjpe_mm, 35.0);
  size_t missing = 0, flagged = 0;
  for (size_t f = 0; f < s.tracks.num_frames(); ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (!s.tracks.has_joint[j]) continue;
      if (!s.tracks.points[f][j].valid()) {
        ++missing;
        EXPECT_TRUE(est->quality[f].filled_mask & (1u << j));
        EXPECT_TRUE(est->positions[f][j].allFinite());
      }
      if (est->quality[f].filled_mask & (1u << j)) ++flagged;
    }
  }
  EXPECT_GT(missing, 50u);
  EXPECT_EQ(flagged, missing);
  EXPECT_GT(report.outliers, 10u);
}

// Long inputs are solved in overlapping segments: the stitched result is as
// accurate as one solve and the summary still says where scale and world come from.
TEST(RobustSolver, SegmentsStitchAndKeepTheSummary) {
  const Scene s = MakeScene("cmu_ccrig_007_04.bvh", 1.0, 90.0);
  LegReconstructorOptions o;
  o.segment_s = 2.0;  // 3.7 s at 60 fps: segments of 120 frames, 60 overlapping.
  o.num_threads = 2;
  o.thigh_m = s.thigh;
  o.shank_m = s.shank;
  ReconstructionReport report;
  std::vector<std::pair<size_t, size_t>> calls;
  auto est = ReconstructLegs(s.tracks, s.camera, o, &report, [&](size_t done, size_t total) {
    calls.emplace_back(done, total);
  });
  ASSERT_TRUE(est.ok()) << est.status().message();
  EXPECT_NE(report.message.find("3 segments"), std::string::npos) << report.message;
  // Progress: once per segment, counting up to the total.
  ASSERT_EQ(calls.size(), 3u);
  for (size_t i = 0; i < calls.size(); ++i) EXPECT_EQ(calls[i], std::make_pair(i + 1, size_t{3}));
  EXPECT_EQ(report.frames, s.tracks.num_frames());
  EXPECT_EQ(report.scale_source, "given limb lengths");
  EXPECT_EQ(report.world_source, "camera extrinsics");
  auto e = Evaluate(s.truth, *est);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(e->overall.mpjpe_mm, 30.0);
  for (size_t f = 0; f < est->num_frames(); ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (!est->has_joint[j]) continue;
      ASSERT_TRUE(est->positions[f][j].allFinite()) << f;
    }
  }
}

// A prior counted once (the pelvis width, the ankle's height, the toes'
// turn) grows with an input longer than the bench's clips, so that its share
// of the evidence stays: a 40 s treadmill walk (two segments of 30 s) is
// solved as well as its first 8 s. Counted once, the 30 s segments widened
// the pelvis to 0.26 m (truth 0.19) and their MPJPE was 26.6 mm where 5 s
// segments gave 21.3.
TEST(RobustSolver, ALongWalkIsSolvedAsWellAsItsFirstSeconds) {
  auto doc = io::bvh::ReadBvh(test::DataFile("mocap/cmu_ccrig_007_04.bvh"));
  ASSERT_TRUE(doc.ok());
  synth::MocapReport mr;
  auto walk = synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  ASSERT_TRUE(walk.ok()) << walk.status().message();
  synth::PathOptions path;
  path.repeat_to_frames = 2400;  // 40 s at 60 Hz.
  path.treadmill = true;
  const JointTrajectories3d truth = synth::LayOnPath(*walk, path);
  ASSERT_EQ(truth.num_frames(), 2400u);
  const double fps = (truth.num_frames() - 1) / (truth.times_s.back() - truth.times_s.front());
  ASSERT_NEAR(fps, 60.0, 0.5);
  synth::CameraPlacement place;
  const camera::CameraModel cam = synth::PlaceCamera(camera::PaperCamera(), truth, place);
  synth::SynthOptions so;
  so.noise_px = 1.0;
  so.keep_offscreen = true;
  synth::SynthReport sr;
  const Tracks2d tracks = *synth::SynthesiseTracks(truth, cam, so, &sr);
  LegReconstructorOptions o;
  o.thigh_m = 0.5 * (MeanLength(truth, Joint::kLHip, Joint::kLKnee) + MeanLength(truth, Joint::kRHip, Joint::kRKnee));
  o.shank_m =
      0.5 * (MeanLength(truth, Joint::kLKnee, Joint::kLAnkle) + MeanLength(truth, Joint::kRKnee, Joint::kRAnkle));
  double mpjpe_mm[2], pelvis_m[2];
  for (int whole : {0, 1}) {
    Tracks2d t = tracks;
    if (!whole) {  // The first 8 s.
      t.frames.resize(480);
      t.times_s.resize(480);
      t.points.resize(480);
    }
    ReconstructionReport report;
    auto est = ReconstructLegs(t, cam, o, &report);
    ASSERT_TRUE(est.ok()) << est.status().message();
    auto e = Evaluate(truth, *est);
    ASSERT_TRUE(e.ok());
    mpjpe_mm[whole] = e->overall.mpjpe_mm;
    pelvis_m[whole] = report.pelvis_width_m;
  }
  EXPECT_LT(mpjpe_mm[1], mpjpe_mm[0] + 2.0) << "40 s " << mpjpe_mm[1] << " mm, its first 8 s " << mpjpe_mm[0];
  EXPECT_NEAR(pelvis_m[1], pelvis_m[0], 0.012) << "pelvis width: 40 s " << pelvis_m[1] << ", 8 s " << pelvis_m[0];
}

// With the lengths free, a long input's probe segments are solved twice:
// alone, then with the lengths the segments share. The second solve starts
// where the first ended (the scene scaled to the shared leg) and runs only
// the last stage; it must land where a solve from the start with the shared
// lengths does, holding them. At 60 Hz the first solve stops after its
// coarse pass and the second is the full-rate pass from there; at 30 Hz (one
// solve) the second is its stage 1 again.
TEST(RobustSolver, TheSecondPassFromTheFirstLandsWhereAFreshSolveDoes) {
  for (const char* clip : {"cmu_ccrig_007_04.bvh", "cmu_ccrig_002_01.bvh"}) {
    SCOPED_TRACE(clip);
    Scene s = MakeScene(clip, 1.0, 60.0);
    if (std::string(clip) == "cmu_ccrig_002_01.bvh") {  // 30 Hz: every other frame.
      Tracks2d half;
      half.has_joint = s.tracks.has_joint;
      for (size_t f = 0; f < s.tracks.num_frames(); f += 2) {
        half.frames.push_back(static_cast<long long>(half.frames.size()));
        half.times_s.push_back(s.tracks.times_s[f]);
        half.points.push_back(s.tracks.points[f]);
      }
      s.tracks = half;
    }
    LegReconstructorOptions o;
    auto in = PrepareInput(s.tracks, s.camera, o);
    ASSERT_TRUE(in.ok()) << in.status().message();
    ReconstructionReport first;
    std::shared_ptr<SegmentEnd> end;
    ASSERT_TRUE(SolveRobustSegment(*in, o, &first, 1, &end).ok());
    ASSERT_TRUE(end != nullptr);
    // Lengths 2 % longer than this segment's own, as the median of others may be.
    SolverInput shared = *in;
    shared.shared_scale = 1.02 * (first.thigh_m + first.shank_m);
    shared.shared_thigh_ratio = first.thigh_m / (first.thigh_m + first.shank_m);
    ReconstructionReport fresh_report, warm_report;
    auto fresh = SolveRobustSegment(shared, o, &fresh_report);
    auto warm = SolveRobustSegment(shared, o, &warm_report, 1, nullptr, end.get());
    ASSERT_TRUE(fresh.ok() && warm.ok());
    EXPECT_NEAR(warm_report.thigh_m + warm_report.shank_m, shared.shared_scale, 1e-12);
    EXPECT_NEAR(warm_report.thigh_m / shared.shared_scale, shared.shared_thigh_ratio, 1e-12);
    EXPECT_LT(warm_report.final_cost, 1.01 * fresh_report.final_cost);
    double sum_mm = 0;
    size_t count = 0;
    for (size_t f = 0; f < warm->num_frames(); ++f) {
      for (int j = 0; j < kNumJoints; ++j) {
        if (!warm->has_joint[j]) continue;
        sum_mm += 1e3 * (warm->positions[f][j] - fresh->positions[f][j]).norm();
        ++count;
      }
    }
    EXPECT_LT(sum_mm / count, 3.0) << "mean distance of the two solves' joints";
  }
}

TEST(RobustSolver, FloorGivesTheScaleWhenLimbLengthsAreUnknown) {
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 0.5, 90.0);
  ReconstructionReport report;
  auto est = ReconstructLegs(s.tracks, s.camera, LegReconstructorOptions(), &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  EXPECT_TRUE(report.metric);
  EXPECT_FALSE(est->normalised);
  EXPECT_NEAR(report.thigh_m + report.shank_m, s.thigh + s.shank, 0.1 * (s.thigh + s.shank));
}

TEST(RobustSolver, WithoutExtrinsicsTheFloorIsUnderTheFeetAndNormalisedOnRequest) {
  const Scene s = MakeScene("cmu_ccrig_002_01.bvh", 0.5, 90.0);
  camera::CameraModel no_pose = s.camera;
  no_pose.has_extrinsics = false;
  no_pose.cam_from_world_rotation.setIdentity();
  no_pose.cam_from_world_translation_m.setZero();
  LegReconstructorOptions o;
  o.thigh_m = s.thigh;
  o.shank_m = s.shank;
  ReconstructionReport report;
  auto est = ReconstructLegs(s.tracks, no_pose, o, &report);
  ASSERT_TRUE(est.ok()) << est.status().message();
  ASSERT_FALSE(report.warnings.empty());
  double low = INFINITY;
  for (size_t f = 0; f < est->num_frames(); ++f) {
    low = std::min({low, est->at(f, Joint::kLAnkle).y(), est->at(f, Joint::kRAnkle).y()});
  }
  EXPECT_GT(low, 0.0);
  EXPECT_LT(low, 0.1);
  auto e = Evaluate(s.truth, *est);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(e->overall.pa_mpjpe_mm, 30.0);  // Same shape, in another world frame.

  o.normalise = true;
  auto norm = ReconstructLegs(s.tracks, no_pose, o, &report);
  ASSERT_TRUE(norm.ok());
  EXPECT_TRUE(norm->normalised);
  EXPECT_NEAR(report.thigh_m + report.shank_m, 1.0, 1e-9);
  const double leg = (norm->at(10, Joint::kLHip) - norm->at(10, Joint::kLKnee)).norm() +
                     (norm->at(10, Joint::kLKnee) - norm->at(10, Joint::kLAnkle)).norm();
  EXPECT_NEAR(leg, 1.0, 1e-6);
}

TEST(RobustSolver, RejectsTracksItCannotUse) {
  Tracks2d t;
  t.Resize(3);
  t.frames = {0, 1, 2};
  t.has_joint[JointIndex(Joint::kLHip)] = true;
  ReconstructionReport report;
  auto r = ReconstructLegs(t, camera::PaperCamera(), LegReconstructorOptions(), &report);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("hip, knee and ankle"), std::string::npos);
  LegReconstructorOptions bad;
  bad.thigh_m = 0.4;
  EXPECT_FALSE(bad.Validate().ok());
}

// A floor that rises is followed, not flattened. cmu_ccrig_007_04's lowest
// ankle climbs about 6 cm over the walk (a ramp, or its capture's floor);
// seen from 2 m up, 12 degrees down, a floor held level put that rise into
// the walk's depth. The first stage finds the rise and the floor's change is
// let follow it (LegReconstructorOptions::kSlopedFloorRiseM).
TEST(RobustSolver, AFloorThatRisesIsFollowed) {
  synth::CameraPlacement place;
  place.yaw_deg = 90;
  place.camera_height_m = 2.0;
  place.pitch_deg = 12;
  const Scene s = MakeScene("cmu_ccrig_007_04.bvh", 1.0, place);
  // The lowest ankle over the first and the last second.
  const auto rise_m = [](const JointTrajectories3d& j) {
    double first = std::numeric_limits<double>::infinity(), last = first;
    const double end_s = j.times_s.back();
    for (size_t f = 0; f < j.num_frames(); ++f) {
      const double low = std::min(j.at(f, Joint::kLAnkle).y(), j.at(f, Joint::kRAnkle).y());
      if (j.times_s[f] < j.times_s.front() + 1.0) first = std::min(first, low);
      if (j.times_s[f] > end_s - 1.0) last = std::min(last, low);
    }
    return last - first;
  };
  ReconstructionReport report, level_report;
  auto est = SolveKnown(s, &report);
  LegReconstructorOptions level;
  level.floor_change_m = LegReconstructorOptions::kFloorChangeKnownLengthsM;
  auto held = SolveKnown(s, &level_report, level);
  ASSERT_TRUE(est.ok() && held.ok());
  const double truth_rise = rise_m(s.truth);
  EXPECT_GT(truth_rise, 0.05);
  auto e = Evaluate(s.truth, *est), h = Evaluate(s.truth, *held);
  ASSERT_TRUE(e.ok() && h.ok());
  // Measured: the truth rises 5.8 cm, the fit 3.2 (1.9 held level); MPJPE
  // 29.7 mm against 43.7 held level.
  EXPECT_GT(rise_m(*est), rise_m(*held) + 0.01);
  // The report says so (the windows' levels: 2.4 cm).
  EXPECT_GT(report.floor_rise_m, LegReconstructorOptions::kSlopedFloorRiseM);
  EXPECT_NE(report.BriefReport().find("the floor found rises"), std::string::npos) << report.BriefReport();
  EXPECT_LT(e->overall.mpjpe_mm, 35.0);
  EXPECT_LT(e->overall.mpjpe_mm + 8.0, h->overall.mpjpe_mm);
}

// The lower toe keeps its height over the floor: late in stance the heel
// and the ankle rise, the toe stays (Bandai's toe joints: the lowest within
// 42-48 mm of the floor, 5th to 95th percentile, on this walk). Held there
// (LegReconstructorOptions::toe_floor_sigma_m) the fit's lowest toe is
// steadier, and so is the walk's height along the view rays.
TEST(RobustSolver, TheLowerToeKeepsItsHeightOverTheFloor) {
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/bandai_1_walk_normal_001.bvh");
  synth::CameraPlacement place;
  place.yaw_deg = 90;
  place.camera_height_m = 1.8;
  place.pitch_deg = 10;
  place.distance_m = 6;
  const Scene s = MakeScene("bandai_1_walk_normal_001.bvh", 1.0, place);
  ASSERT_TRUE(s.tracks.has_joint[JointIndex(Joint::kLToe)]);
  // The lowest toe's spread over the frames, 10th to 90th percentile.
  const auto spread_m = [](const JointTrajectories3d& j) {
    std::vector<double> low;
    for (size_t f = 0; f < j.num_frames(); ++f)
      low.push_back(std::min(j.at(f, Joint::kLToe).y(), j.at(f, Joint::kRToe).y()));
    std::sort(low.begin(), low.end());
    return low[low.size() * 9 / 10] - low[low.size() / 10];
  };
  LegReconstructorOptions off;
  off.toe_floor_sigma_m = 0;
  ReconstructionReport report, off_report;
  auto est = SolveKnown(s, &report), free = SolveKnown(s, &off_report, off);
  ASSERT_TRUE(est.ok() && free.ok());
  auto e = Evaluate(s.truth, *est), h = Evaluate(s.truth, *free);
  ASSERT_TRUE(e.ok() && h.ok());
  // Measured: the truth's spread 2.3 mm, the fit's 9.7 (11.6 with the toes
  // free); MPJPE 22.8 mm against 23.3.
  EXPECT_LT(spread_m(*est) + 0.001, spread_m(*free));
  EXPECT_LT(e->overall.mpjpe_mm, h->overall.mpjpe_mm);
}

}  // namespace
}  // namespace gaitlift::reconstruct
