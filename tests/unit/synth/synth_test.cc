// synth against an independent forward kinematics (assimp's BVH loader) and
// an independent projection (OpenCV's projectPoints).
#include "gaitlift/synth/synth.h"

#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/calib3d.hpp>

#include "gaitlift/core/units.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/synth/mocap_joints.h"
#include "test_data.h"

namespace gaitlift::synth {
namespace {

struct Clip {
  std::string file;
  bool walking;
  std::string l_hip, l_knee, l_ankle, r_hip, r_knee, r_ankle;
  double metres_per_unit;
};

const std::vector<Clip> kClips = {
    {"bandai_1_walk_normal_001.bvh", true, "UpperLeg_L", "LowerLeg_L", "Foot_L", "UpperLeg_R", "LowerLeg_R", "Foot_R", 0.01},
    {"bandai_2_walk-turn-left_normal_001.bvh", true, "UpperLeg_L", "LowerLeg_L", "Foot_L", "UpperLeg_R", "LowerLeg_R",
     "Foot_R", 0.01},
    {"bandai_2_run_normal_001.bvh", false, "UpperLeg_L", "LowerLeg_L", "Foot_L", "UpperLeg_R", "LowerLeg_R", "Foot_R", 0.01},
    {"cmu_ccrig_002_01.bvh", true, "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot", "CC_Base_R_Thigh",
     "CC_Base_R_Calf", "CC_Base_R_Foot", 0.01},
    {"cmu_ccrig_007_04.bvh", true, "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot", "CC_Base_R_Thigh",
     "CC_Base_R_Calf", "CC_Base_R_Foot", 0.01},
    {"cmu_cgspeedmax_131_01.bvh", true, "LeftHip", "LeftKnee", "LeftAnkle", "RightHip", "RightKnee", "RightAnkle",
     0.0254 / 0.45},
    {"cmu_cgspeedmb_01_01_jumps_turn.bvh", false, "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg",
     "RightFoot", 0.0254 / 0.45},
    {"sfu_nus_0005_Walking001.bvh", true, "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot",
     0.0254},
};

std::string MocapPath(const std::string& f) { return test::DataFile("mocap/" + f); }

// World positions (file units) of named nodes at every animation key, by
// assimp's own BVH loader and node transforms.
std::vector<std::map<std::string, Eigen::Vector3d>> AssimpPositions(const std::string& path,
                                                                    const std::vector<std::string>& names) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  EXPECT_NE(scene, nullptr) << importer.GetErrorString();
  if (!scene || scene->mNumAnimations == 0) return {};
  const aiAnimation* anim = scene->mAnimations[0];
  std::map<std::string, const aiNodeAnim*> channels;
  unsigned keys = 0;
  for (unsigned c = 0; c < anim->mNumChannels; ++c) {
    channels[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];
    keys = std::max(keys, anim->mChannels[c]->mNumRotationKeys);
  }
  std::vector<std::map<std::string, Eigen::Vector3d>> out(keys);
  for (unsigned k = 0; k < keys; ++k) {
    std::function<void(const aiNode*, const aiMatrix4x4&)> walk = [&](const aiNode* node, const aiMatrix4x4& parent) {
      aiMatrix4x4 local = node->mTransformation;
      const auto it = channels.find(node->mName.C_Str());
      if (it != channels.end()) {
        const aiNodeAnim* ch = it->second;
        const aiVector3D p = ch->mPositionKeys[std::min(k, ch->mNumPositionKeys - 1)].mValue;
        const aiQuaternion q = ch->mRotationKeys[std::min(k, ch->mNumRotationKeys - 1)].mValue;
        local = aiMatrix4x4(aiVector3D(1, 1, 1), q, p);
      }
      const aiMatrix4x4 world = parent * local;
      for (const std::string& n : names) {
        if (n == node->mName.C_Str()) out[k][n] = Eigen::Vector3d(world.a4, world.b4, world.c4);
      }
      for (unsigned c = 0; c < node->mNumChildren; ++c) walk(node->mChildren[c], world);
    };
    walk(scene->mRootNode, aiMatrix4x4());
  }
  return out;
}

void PrintTo(const Clip& c, std::ostream* os) { *os << c.file; }

class SynthClip : public ::testing::TestWithParam<Clip> {};

TEST_P(SynthClip, PairwiseDistancesMatchAssimpForwardKinematicsWithin1mm) {
  const Clip& clip = GetParam();
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/" + clip.file);
  auto doc = io::bvh::ReadBvh(MocapPath(clip.file));
  ASSERT_TRUE(doc.ok()) << doc.status().message();
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  EXPECT_DOUBLE_EQ(report.metres_per_unit, clip.metres_per_unit) << report.unit_name;

  const std::vector<std::string> names = {clip.l_hip, clip.l_knee, clip.l_ankle, clip.r_hip, clip.r_knee, clip.r_ankle};
  const auto ref = AssimpPositions(MocapPath(clip.file), names);
  ASSERT_EQ(static_cast<long long>(ref.size()), doc->num_frames);
  const std::vector<std::pair<int, int>> pairs = {{0, 1}, {1, 2}, {3, 4}, {4, 5}, {0, 3}, {2, 5}};
  const Joint ours[6] = {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kRHip, Joint::kRKnee, Joint::kRAnkle};
  double worst_m = 0.0;
  for (size_t f = 0; f < truth->num_frames(); ++f) {
    const auto& r = ref[static_cast<size_t>(truth->frames[f])];
    for (const auto& [a, b] : pairs) {
      const double d_ref = (r.at(names[a]) - r.at(names[b])).norm() * clip.metres_per_unit;
      const double d_ours = (truth->at(f, ours[a]) - truth->at(f, ours[b])).norm();
      worst_m = std::max(worst_m, std::abs(d_ref - d_ours));
    }
  }
  EXPECT_LT(worst_m, 1e-3) << clip.file;
  RecordProperty("worst_pairwise_difference_m", std::to_string(worst_m));
}

TEST_P(SynthClip, BonesAreRigidLeftIsLeftAndFeetReachTheFloor) {
  const Clip& clip = GetParam();
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/" + clip.file);
  auto doc = io::bvh::ReadBvh(MocapPath(clip.file));
  ASSERT_TRUE(doc.ok());
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  ASSERT_TRUE(truth.ok());
  const size_t n = truth->num_frames();
  for (Side s : {Side::kLeft, Side::kRight}) {
    const LegJoints leg = LegOf(s);
    for (auto [a, b] : {std::pair{leg.hip, leg.knee}, std::pair{leg.knee, leg.ankle}}) {
      double lo = INFINITY, hi = 0;
      for (size_t f = 0; f < n; ++f) {
        const double d = (truth->at(f, a) - truth->at(f, b)).norm();
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
      EXPECT_LT(hi - lo, 1e-3) << clip.file << " bone " << JointName(a) << "-" << JointName(b);
    }
  }
  if (!clip.walking) return;
  // Left is left: the left hip lies on the walker's left of where the feet
  // point (ankle to toe); a mirrored labelling would give a cosine near -1.
  ASSERT_TRUE(truth->has_joint[JointIndex(Joint::kLToe)]) << clip.file;
  size_t mirrored = 0;
  double mean_cos = 0;
  for (size_t f = 0; f < n; ++f) {
    Eigen::Vector3d fwd = (truth->at(f, Joint::kLToe) - truth->at(f, Joint::kLAnkle)) +
                          (truth->at(f, Joint::kRToe) - truth->at(f, Joint::kRAnkle));
    fwd.y() = 0;
    const Eigen::Vector3d left_dir = Eigen::Vector3d::UnitY().cross(fwd.normalized());
    const double c = (truth->at(f, Joint::kLHip) - truth->at(f, Joint::kRHip)).normalized().dot(left_dir);
    mean_cos += c;
    if (c < -0.5) ++mirrored;
  }
  EXPECT_EQ(mirrored, 0u) << clip.file;
  EXPECT_GT(mean_cos / static_cast<double>(n), 0.8) << clip.file;
  // The floor is where the feet are: the lowest foot joint touches y = 0 within a few cm and never sinks.
  std::vector<double> lows;
  for (size_t f = 0; f < n; ++f) {
    double low = INFINITY;
    for (Joint j : {Joint::kLAnkle, Joint::kRAnkle, Joint::kLToe, Joint::kRToe}) {
      if (truth->has_joint[JointIndex(j)]) low = std::min(low, truth->at(f, j).y());
    }
    lows.push_back(low);
  }
  std::sort(lows.begin(), lows.end());
  EXPECT_GT(lows.front(), -0.03) << clip.file;
  EXPECT_LT(lows[lows.size() / 50], 0.12) << clip.file;
  EXPECT_GT(lows[lows.size() / 50], -0.01) << clip.file;
}

TEST_P(SynthClip, ZeroNoiseTracksReprojectTheTruthWithin1e6px) {
  const Clip& clip = GetParam();
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/" + clip.file);
  auto doc = io::bvh::ReadBvh(MocapPath(clip.file));
  ASSERT_TRUE(doc.ok());
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  ASSERT_TRUE(truth.ok());
  camera::CameraModel intr = camera::PaperCamera();
  intr.distortion = {-0.12, 0.03, 0.0005, -0.0004, 0.002};
  for (double yaw : {90.0, 60.0}) {
    CameraPlacement place;
    place.yaw_deg = yaw;
    const camera::CameraModel cam = PlaceCamera(intr, *truth, place);
    SynthReport sr;
    auto tracks = SynthesiseTracks(*truth, cam, SynthOptions(), &sr);
    ASSERT_TRUE(tracks.ok()) << tracks.status().message();
    auto back = io::ParseTracksCsv(io::FormatTracksCsv(*tracks), "t.csv", nullptr);
    ASSERT_TRUE(back.ok());
    cv::Mat R(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R.at<double>(i, j) = cam.cam_from_world_rotation(i, j);
      tvec.at<double>(i) = cam.cam_from_world_translation_m(i);
    }
    cv::Rodrigues(R, rvec);
    const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
    double worst = 0;
    size_t seen = 0;
    for (size_t f = 0; f < truth->num_frames(); ++f) {
      for (int j = 0; j < kNumJoints; ++j) {
        const Observation2d& o = back->points[f][j];
        if (!o.valid()) continue;
        const Eigen::Vector3d& p = truth->positions[f][j];
        std::vector<cv::Point2d> px;
        cv::projectPoints(std::vector<cv::Point3d>{{p.x(), p.y(), p.z()}}, rvec, tvec, K, cam.distortion, px);
        worst = std::max({worst, std::abs(px[0].x - o.x_px), std::abs(px[0].y - o.y_px)});
        ++seen;
      }
    }
    EXPECT_GT(seen, truth->num_frames());  // At least a few joints per frame on average.
    EXPECT_LT(worst, 1e-6) << clip.file << " yaw " << yaw;
    EXPECT_EQ(seen, sr.observations);
  }
}

INSTANTIATE_TEST_SUITE_P(SharedMocap, SynthClip, ::testing::ValuesIn(kClips),
                         [](const ::testing::TestParamInfo<Clip>& info) {
                           std::string n = info.param.file.substr(0, info.param.file.size() - 4);
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

TEST(Synth, NoiseIsSeededAndHasTheAskedSpread) {
  auto doc = io::bvh::ReadBvh(MocapPath("cmu_ccrig_007_04.bvh"));
  ASSERT_TRUE(doc.ok());
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  ASSERT_TRUE(truth.ok());
  const camera::CameraModel cam = PlaceCamera(camera::PaperCamera(), *truth, CameraPlacement());
  SynthOptions clean, noisy;
  noisy.noise_px = 2.0;
  noisy.seed = 42;
  SynthReport r0, r1, r2;
  auto t0 = SynthesiseTracks(*truth, cam, clean, &r0);
  auto t1 = SynthesiseTracks(*truth, cam, noisy, &r1);
  auto t2 = SynthesiseTracks(*truth, cam, noisy, &r2);
  ASSERT_TRUE(t0.ok() && t1.ok() && t2.ok());
  EXPECT_EQ(io::FormatTracksCsv(*t1), io::FormatTracksCsv(*t2));
  double sum2 = 0;
  size_t n = 0;
  for (size_t f = 0; f < t0->num_frames(); ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (!t0->points[f][j].valid()) continue;
      sum2 += std::pow(t1->points[f][j].x_px - t0->points[f][j].x_px, 2);
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(n)), 2.0, 0.1);
  SynthOptions drop;
  drop.dropout = 0.1;
  SynthReport rd;
  ASSERT_TRUE(SynthesiseTracks(*truth, cam, drop, &rd).ok());
  EXPECT_NEAR(static_cast<double>(rd.dropped) / static_cast<double>(r0.observations), 0.1, 0.02);
}

}  // namespace
}  // namespace gaitlift::synth

namespace gaitlift::synth {
namespace {

JointTrajectories3d Walk() {
  auto doc = io::bvh::ReadBvh(MocapPath("cmu_ccrig_002_01.bvh"));
  EXPECT_TRUE(doc.ok());
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  EXPECT_TRUE(truth.ok());
  return *truth;
}

double Length(const JointTrajectories3d& t, size_t f, Joint a, Joint b) { return (t.at(f, a) - t.at(f, b)).norm(); }

void ExpectSameLimbs(const JointTrajectories3d& a, const JointTrajectories3d& b) {
  for (size_t f = 0; f < a.num_frames(); ++f) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      EXPECT_NEAR(Length(a, f, lj.hip, lj.knee), Length(b, f, lj.hip, lj.knee), 1e-9);
      EXPECT_NEAR(Length(a, f, lj.knee, lj.ankle), Length(b, f, lj.knee, lj.ankle), 1e-9);
      EXPECT_NEAR(Length(a, f, lj.ankle, lj.toe), Length(b, f, lj.ankle, lj.toe), 1e-9);
    }
  }
}

// The recorded walk bent onto a circle of this radius, upright.
JointTrajectories3d Bent(double radius_m) {
  PathOptions bend;
  bend.kind = PathOptions::Kind::kCircle;
  bend.radius_m = radius_m;
  bend.lean = false;
  return LayOnPath(Walk(), bend);
}

// A walk looped with --repeat-to to this many frames, on a treadmill.
JointTrajectories3d LoopedInPlace(const JointTrajectories3d& walk, size_t frames) {
  PathOptions loop;
  loop.repeat_to_frames = frames;
  loop.treadmill = true;
  return LayOnPath(walk, loop);
}

// The hip line's heading about the vertical (right hip -> left hip).
double Facing(const JointTrajectories3d& t, size_t f) {
  const Eigen::Vector3d left = t.at(f, Joint::kLHip) - t.at(f, Joint::kRHip);
  return std::atan2(left.x(), left.z());
}

TEST(SynthPath, CircleKeepsEachFrameRigidAndFollowsTheRadius) {
  const JointTrajectories3d walk = Walk();
  for (double radius : {1.5, -2.0}) {
    PathOptions path;
    path.kind = PathOptions::Kind::kCircle;
    path.radius_m = radius;
    path.lean = false;
    WalkGeometry g;
    const JointTrajectories3d loop = LayOnPath(walk, path, &g);
    // Leaning into the bend puts the hips over a point nearer the centre than the feet.
    path.lean = true;
    const JointTrajectories3d leaning = LayOnPath(walk, path);
    ExpectSameLimbs(walk, leaning);
    const size_t mid = walk.num_frames() / 2;
    auto from_axis = [&](const JointTrajectories3d& t, Joint j) {
      Eigen::Vector3d v = t.at(mid, j) - g.middle_m;
      v.y() = 0;
      return v.norm();
    };
    EXPECT_LT(from_axis(leaning, Joint::kMidHip) - from_axis(loop, Joint::kMidHip), -0.02) << radius;
    ExpectSameLimbs(walk, loop);
    const Eigen::Vector3d d = WalkingDirection(walk);
    const Eigen::Vector3d start = walk.at(0, Joint::kMidHip);
    for (size_t f = 0; f < walk.num_frames(); ++f) {
      // The frame's heights stay; its mid-hip keeps its offset across the
      // recorded line, now measured from the circle.
      EXPECT_NEAR(loop.at(f, Joint::kLAnkle).y(), walk.at(f, Joint::kLAnkle).y(), 1e-12);
      Eigen::Vector3d off = walk.at(f, Joint::kMidHip) - start;
      const double lateral = off.dot(Eigen::Vector3d::UnitY().cross(d));
      Eigen::Vector3d from_centre = loop.at(f, Joint::kMidHip) - g.middle_m;
      from_centre.y() = 0;
      EXPECT_NEAR(from_centre.norm(), std::abs(radius - lateral), 1e-9);
    }
    // The walk turns by distance / radius: the pelvis's facing at the end.
    const size_t n = walk.num_frames() - 1;
    const double s = (walk.at(n, Joint::kMidHip) - start).dot(d);
    auto facing = [](const JointTrajectories3d& t, size_t f) {
      const Eigen::Vector3d left = t.at(f, Joint::kLHip) - t.at(f, Joint::kRHip);
      return std::atan2(left.x(), left.z());
    };
    const double turned = std::remainder((facing(loop, n) - facing(loop, 0)) - (facing(walk, n) - facing(walk, 0)), 2 * M_PI);
    EXPECT_NEAR(turned, std::remainder(s / radius, 2 * M_PI), 1e-9) << radius;
  }
}

// A walk that curves, looped with --repeat-to, joins its repeats without
// turning back: the stretch's turn is taken out evenly over it (SFU's
// Walking001 turns 34 degrees in 8 s; each join was a 34-degree jump of the
// pelvis in one frame), the limbs stay rigid and a treadmill keeps the
// walker in place.
TEST(SynthPath, ARepeatedCurvingWalkJoinsWithoutTurningBack) {
  const JointTrajectories3d curving = Bent(6.0);
  const size_t n = curving.num_frames();
  ASSERT_GT(std::abs(std::remainder(Facing(curving, n - 1) - Facing(curving, 0), 2 * M_PI)), DegToRad(20));
  const JointTrajectories3d t = LoopedInPlace(curving, 4 * n);
  ASSERT_EQ(t.num_frames(), 4 * n);
  double worst_rad = 0;
  for (size_t f = 1; f < t.num_frames(); ++f) {
    worst_rad = std::max(worst_rad, std::abs(std::remainder(Facing(t, f) - Facing(t, f - 1), 2 * M_PI)));
    for (Side side : {Side::kLeft, Side::kRight}) {
      const LegJoints lj = LegOf(side);
      EXPECT_NEAR(Length(t, f, lj.hip, lj.knee), Length(t, f - 1, lj.hip, lj.knee), 0.02) << f;
    }
  }
  // The recorded walk's own largest change in a frame (120 Hz) is well under this.
  EXPECT_LT(RadToDeg(worst_rad), 3.0);
  Eigen::Vector3d drift = t.at(t.num_frames() - 1, Joint::kMidHip) - t.at(0, Joint::kMidHip);
  drift.y() = 0;
  EXPECT_LT(drift.norm(), 0.5) << "m: on a treadmill the walker stays";
}

// A walk that turns (here half a circle) looped: the stretch is chosen by
// how well its ends' poses match with the heading taken out, so the
// repeats join without the joints jumping. Chosen in world axes, the ends
// of a turning walk faced apart and the knees and ankles jumped 10-30 cm at
// every join (Bandai-Namco's 96-degree turn looped to 100k frames: a swap
// "repaired" at each join, and the fit refused).
TEST(SynthPath, ARepeatedTurningWalkJoinsWherePosesMatch) {
  const JointTrajectories3d turning = Bent(1.5);
  const size_t n = turning.num_frames();
  ASSERT_GT(std::abs(std::remainder(Facing(turning, n - 1) - Facing(turning, 0), 2 * M_PI)), DegToRad(90));
  // The largest second difference of a knee or ankle over frames (m).
  auto jerkiest = [](const JointTrajectories3d& t) {
    double worst_m = 0;
    for (size_t f = 2; f < t.num_frames(); ++f) {
      for (Joint j : {Joint::kLKnee, Joint::kRKnee, Joint::kLAnkle, Joint::kRAnkle}) {
        worst_m = std::max(worst_m, (t.at(f, j) - 2 * t.at(f - 1, j) + t.at(f - 2, j)).norm());
      }
    }
    return worst_m;
  };
  const JointTrajectories3d t = LoopedInPlace(turning, 4 * n);
  EXPECT_LT(FindCycleStretch(turning).mismatch_m, 0.03);
  EXPECT_LT(jerkiest(t), 2.0 * jerkiest(turning)) << "recorded " << jerkiest(turning) << " m";
}

TEST(SynthPath, HipWidthAndSplayKeepTheLimbs) {
  const JointTrajectories3d walk = Walk();
  PathOptions path;
  path.hip_width_m = 0.097;
  path.leg_splay_deg = 15;
  const JointTrajectories3d t = LayOnPath(walk, path);
  ExpectSameLimbs(walk, t);
  for (size_t f = 0; f < t.num_frames(); ++f) EXPECT_NEAR(Length(t, f, Joint::kLHip, Joint::kRHip), 0.097, 1e-12);
  // The left thigh turned outwards (to the walker's left) about the vertical.
  auto yaw = [](const JointTrajectories3d& w, size_t f, Joint a, Joint b) {
    const Eigen::Vector3d v = w.at(f, b) - w.at(f, a);
    return std::atan2(v.x(), v.z());
  };
  const size_t f = walk.num_frames() / 2;
  EXPECT_NEAR(
      std::remainder(yaw(t, f, Joint::kLHip, Joint::kLAnkle) - yaw(walk, f, Joint::kLHip, Joint::kLAnkle), 2 * M_PI),
      DegToRad(15), 1e-9);
  EXPECT_NEAR(
      std::remainder(yaw(t, f, Joint::kRHip, Joint::kRAnkle) - yaw(walk, f, Joint::kRHip, Joint::kRAnkle), 2 * M_PI),
      -DegToRad(15), 1e-9);
}

TEST(SynthPath, PitchedCameraLooksDownFromItsHeight) {
  const JointTrajectories3d walk = Walk();
  CameraPlacement place;
  place.camera_height_m = 1.8;
  place.pitch_deg = 12;
  const camera::CameraModel cam = PlaceCamera(camera::PaperCamera(), walk, place);
  EXPECT_NEAR(cam.CentreInWorld().y(), 1.8, 1e-12);
  const Eigen::Vector3d axis = cam.cam_from_world_rotation.row(2).transpose();
  EXPECT_NEAR(axis.y(), -std::sin(DegToRad(12)), 1e-12);
  EXPECT_NEAR((cam.cam_from_world_rotation * cam.cam_from_world_rotation.transpose() - Eigen::Matrix3d::Identity()).norm(), 0,
              1e-12);
  EXPECT_NEAR(cam.cam_from_world_rotation.determinant(), 1, 1e-12);
  // The image's x axis stays horizontal (no roll).
  EXPECT_NEAR(cam.cam_from_world_rotation(0, 1), 0, 1e-12);
}

TEST(SynthDetector, BiasIsSteadyJitterIsCorrelatedSwapsExchangeTheLowerLegs) {
  const JointTrajectories3d walk = Walk();
  const camera::CameraModel cam = PlaceCamera(camera::PaperCamera(), walk, CameraPlacement());
  SynthOptions clean;
  clean.keep_offscreen = true;
  SynthReport r;
  auto t0 = SynthesiseTracks(walk, cam, clean, &r);
  ASSERT_TRUE(t0.ok());
  SynthOptions biased = clean;
  biased.detector_bias = 0.03;
  auto tb = SynthesiseTracks(walk, cam, biased, &r);
  ASSERT_TRUE(tb.ok());
  // The knee's offset is a body-fixed 3D shift: steady in the image from
  // frame to frame (it changes only with the pose), and of the asked size.
  double sum = 0, sum_step = 0;
  for (size_t f = 1; f < walk.num_frames(); ++f) {
    const auto off = [&](size_t g) {
      return Eigen::Vector2d(tb->at(g, Joint::kLKnee).x_px - t0->at(g, Joint::kLKnee).x_px,
                             tb->at(g, Joint::kLKnee).y_px - t0->at(g, Joint::kLKnee).y_px);
    };
    sum += off(f).norm();
    sum_step += (off(f) - off(f - 1)).norm();
  }
  EXPECT_GT(sum / walk.num_frames(), 1.0);
  EXPECT_LT(sum_step, 0.2 * sum);
  SynthOptions jitter = clean;
  jitter.detector_jitter_px = 2.0;
  auto tj = SynthesiseTracks(walk, cam, jitter, &r);
  ASSERT_TRUE(tj.ok());
  double s11 = 0, s01 = 0;
  for (size_t f = 1; f < walk.num_frames(); ++f) {
    const double a = tj->at(f, Joint::kRAnkle).x_px - t0->at(f, Joint::kRAnkle).x_px;
    const double b = tj->at(f - 1, Joint::kRAnkle).x_px - t0->at(f - 1, Joint::kRAnkle).x_px;
    s11 += a * a;
    s01 += a * b;
  }
  EXPECT_NEAR(std::sqrt(s11 / (walk.num_frames() - 1)), 2.0, 0.8);
  EXPECT_GT(s01 / s11, 0.6);  // exp(-1/60 / 0.1) = 0.85 at 60 fps.
  SynthOptions swaps = clean;
  swaps.swap_rate = 1.0;
  SynthReport rs;
  auto ts = SynthesiseTracks(walk, cam, swaps, &rs);
  ASSERT_TRUE(ts.ok());
  EXPECT_GT(rs.swapped_frames, 10u);
  size_t exchanged = 0;
  for (size_t f = 0; f < walk.num_frames(); ++f) {
    EXPECT_EQ(ts->at(f, Joint::kLHip).x_px, t0->at(f, Joint::kLHip).x_px);
    if (ts->at(f, Joint::kLAnkle).x_px == t0->at(f, Joint::kRAnkle).x_px &&
        ts->at(f, Joint::kRKnee).y_px == t0->at(f, Joint::kLKnee).y_px) {
      ++exchanged;
    }
  }
  EXPECT_EQ(exchanged, rs.swapped_frames);
}

}  // namespace
}  // namespace gaitlift::synth
