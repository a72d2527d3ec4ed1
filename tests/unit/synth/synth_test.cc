// synth against an independent forward kinematics (assimp's BVH loader) and
// an independent projection (OpenCV's projectPoints).
#include "gaitlift/synth/synth.h"

#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/calib3d.hpp>

#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/synth/mocap_joints.h"
#include "test_config.h"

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

std::string MocapPath(const std::string& f) {
  return (std::filesystem::path(GAITLIFT_SHARED_DATA_DIR) / "mocap" / f).string();
}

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
  auto doc = bvh::ReadBvh(MocapPath(clip.file));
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
  auto doc = bvh::ReadBvh(MocapPath(clip.file));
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
  auto doc = bvh::ReadBvh(MocapPath(clip.file));
  ASSERT_TRUE(doc.ok());
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  ASSERT_TRUE(truth.ok());
  camera::CameraModel intr = camera::PaperCamera();
  intr.distortion = {-0.12, 0.03, 0.0005, -0.0004, 0.002};
  for (double yaw : {90.0, 60.0}) {
    CameraPlacement place;
    place.yaw_deg = yaw;
    const camera::CameraModel cam = PlaceLevelCamera(intr, *truth, place);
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
  auto doc = bvh::ReadBvh(MocapPath("sfu_nus_0005_Walking001.bvh"));
  ASSERT_TRUE(doc.ok());
  MocapReport report;
  auto truth = MocapToJoints(*doc, MocapOptions(), &report);
  ASSERT_TRUE(truth.ok());
  const camera::CameraModel cam = PlaceLevelCamera(camera::PaperCamera(), *truth, CameraPlacement());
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
