// Retarget a real walk onto the default avatar, write BVH and glTF, read them
// back: forward kinematics of what was written equals the avatar's joints.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "gaitlift/exporters/bvh_exporter.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gaitlift/io/bvh_document.h"
#include "gaitlift/retarget/retargeter.h"
#include "gaitlift/synth/mocap_joints.h"
#include "test_data.h"

namespace gaitlift {
namespace {

struct Fixture {
  JointTrajectories3d joints;
  retarget::Avatar avatar;
  anim::AnimationClip clip;
};

Fixture Make(retarget::NamePreset preset = retarget::NamePreset::kMixamo) {
  Fixture fx;
  auto doc = io::bvh::ReadBvh(test::DataFile("mocap/cmu_ccrig_002_01.bvh"));
  EXPECT_TRUE(doc.ok());
  synth::MocapReport mr;
  fx.joints = *synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  auto body = retarget::MeasureBody(fx.joints);
  EXPECT_TRUE(body.ok());
  fx.avatar = retarget::MakeDefaultAvatar(*body, preset);
  retarget::RetargetReport rr;
  auto clip = retarget::RetargetToAvatar(fx.joints, fx.avatar, retarget::RetargetOptions(), &rr);
  EXPECT_TRUE(clip.ok()) << clip.status().message();
  fx.clip = *clip;
  // Mocap bones are rigid, so the sized avatar lands on the mocap joints.
  EXPECT_LT(rr.max_joint_error_m, 0.005);
  return fx;
}

TEST(Retarget, AvatarIsUprightFacesForwardAndKneesBendBackwards) {
  const Fixture fx = Make();
  const auto& sk = fx.avatar.skeleton;
  EXPECT_EQ(sk.joints[0].name, "Hips");
  EXPECT_GE(sk.Find("LeftToeBase"), 0);
  EXPECT_GE(sk.Find("Head"), 0);
  std::vector<Eigen::Isometry3d> w;
  for (size_t f = 0; f < fx.clip.num_frames(); f += 10) {
    anim::WorldTransforms(sk, fx.clip, f, &w);
    EXPECT_GT(w[sk.Find("Head")].translation().y(), w[0].translation().y() + 0.3);
    // Arms hang down beside the body.
    EXPECT_LT(w[sk.Find("LeftHand")].translation().y(), w[sk.Find("LeftArm")].translation().y() - 0.3);
  }
}

TEST(BvhExport, ReadsBackWithTheSameWorldPositionsInEveryOrder) {
  const Fixture fx = Make();
  for (const char* order : {"ZXY", "XYZ", "YZX", "ZYX"}) {
    exporters::BvhExportOptions o;
    o.rotation_order = order;
    auto text = exporters::FormatBvh(fx.avatar.skeleton, fx.clip, o);
    ASSERT_TRUE(text.ok()) << text.status().message();
    auto doc = io::bvh::ParseBvh(*text, "x.bvh");
    ASSERT_TRUE(doc.ok()) << doc.status().message();
    ASSERT_EQ(doc->num_frames, static_cast<long long>(fx.clip.num_frames()));
    std::vector<Eigen::Isometry3d> ours, theirs;
    double worst = 0, jump = 0;
    for (size_t f = 0; f < fx.clip.num_frames(); ++f) {
      anim::WorldTransforms(fx.avatar.skeleton, fx.clip, f, &ours);
      io::bvh::GlobalTransforms(*doc, static_cast<long long>(f), io::bvh::PositionReading::kAddToOffset, &theirs);
      for (size_t j = 0; j < ours.size(); ++j) {
        const int k = doc->Find(fx.avatar.skeleton.joints[j].name);
        ASSERT_GE(k, 0);
        worst = std::max(worst, (ours[j].translation() - theirs[k].translation()).norm());
      }
      if (f > 0) {
        for (int c = 0; c < doc->num_channels; ++c) jump = std::max(jump, std::abs(doc->value(f, c) - doc->value(f - 1, c)));
      }
    }
    EXPECT_LT(worst, 1e-5) << order;
    EXPECT_LT(jump, 90.0) << order << ": Euler curves jump";
  }
}

TEST(BvhExport, FollowsTheImporterRules) {
  const Fixture fx = Make(retarget::NamePreset::kMixamoRig);
  exporters::BvhExportOptions o;
  o.units_per_metre = 100;
  auto text = exporters::FormatBvh(fx.avatar.skeleton, fx.clip, o);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text->find('\r'), std::string::npos);
  EXPECT_EQ(text->find(":", text->find("ROOT")), text->find("Frames:") + 6);  // no ":" in names
  EXPECT_NE(text->find("ROOT mixamorig_Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"),
            std::string::npos);
  EXPECT_NE(text->find("Frame Time: 0.0166670000"), std::string::npos) << text->substr(text->find("MOTION"), 60);
  EXPECT_EQ(text->find(",", text->find("MOTION")), std::string::npos);
  auto again = exporters::FormatBvh(fx.avatar.skeleton, fx.clip, o);
  EXPECT_EQ(*text, *again);
}

// The motion rows are formatted in parallel parts, each resuming the Euler
// angles' frame-to-frame continuity where the part before ends: a walk
// turning twice round (the heading passes +-180 degrees, where continuity
// decides the angles written) gives the same text on any number of threads.
TEST(BvhExport, TheTextDoesNotDependOnTheThreads) {
  const Fixture fx = Make();
  anim::AnimationClip clip = fx.clip;
  const size_t n0 = fx.clip.num_frames();
  clip.root_translation_m.clear();
  clip.local_rotation.clear();
  for (int copy = 0; copy < 18; ++copy) {
    for (size_t f = 0; f < n0; ++f) {
      clip.root_translation_m.push_back(fx.clip.root_translation_m[f]);
      clip.local_rotation.push_back(fx.clip.local_rotation[f]);
    }
  }
  const size_t n = clip.num_frames();
  ASSERT_GE(n, 3000u);
  for (size_t f = 0; f < n; ++f) {
    const double turn = 4.0 * M_PI * static_cast<double>(f) / static_cast<double>(n);
    clip.local_rotation[f][0] = Eigen::Quaterniond(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitY())) * clip.local_rotation[f][0];
  }
  for (const char* order : {"ZXY", "XYZ"}) {
    exporters::BvhExportOptions o;
    o.rotation_order = order;
    auto one = exporters::FormatBvh(fx.avatar.skeleton, clip, o);
    ASSERT_TRUE(one.ok());
    if (std::string(order) == "ZXY") {
      // Continuity: the root's heading (its Yrotation, the sixth value) has
      // run past 360 degrees by the last frame instead of wrapping.
      const size_t last = one->rfind('\n', one->size() - 2) + 1;
      std::istringstream row(one->substr(last));
      double v[6];
      for (double& x : v) row >> x;
      EXPECT_GT(std::abs(v[5]), 360.0) << one->substr(last, 80);
    }
    for (int threads : {2, 3}) {
      o.threads = threads;
      auto parts = exporters::FormatBvh(fx.avatar.skeleton, clip, o);
      ASSERT_TRUE(parts.ok());
      EXPECT_TRUE(*parts == *one) << order << " on " << threads << " threads";
    }
  }
  exporters::BvhExportOptions bad;
  bad.threads = 0;
  EXPECT_FALSE(exporters::FormatBvh(fx.avatar.skeleton, clip, bad).ok());
}

TEST(GltfExport, ReadsBackWithTheSameWorldPositions) {
  const Fixture fx = Make();
  const std::string dir = ::testing::TempDir();
  for (const char* name : {"walk.glb", "walk.gltf"}) {
    const std::string path = dir + "/" + name;
    auto files = exporters::FormatGltf(fx.avatar.skeleton, fx.clip, path, exporters::GltfExportOptions());
    ASSERT_TRUE(files.ok()) << files.status().message();
    ASSERT_EQ(files->size(), std::string(name) == "walk.glb" ? 1u : 2u);
    ASSERT_TRUE(WriteFilesAtomically(*files).ok());
    auto back = exporters::ReadGltfClip(path);
    ASSERT_TRUE(back.ok()) << back.status().message();
    ASSERT_EQ(back->clip.num_frames(), fx.clip.num_frames());
    std::vector<Eigen::Isometry3d> ours, theirs;
    double worst = 0;
    for (size_t f = 0; f < fx.clip.num_frames(); ++f) {
      anim::WorldTransforms(fx.avatar.skeleton, fx.clip, f, &ours);
      anim::WorldTransforms(back->skeleton, back->clip, f, &theirs);
      for (size_t j = 0; j < ours.size(); ++j) {
        const int k = back->skeleton.Find(fx.avatar.skeleton.joints[j].name);
        ASSERT_GE(k, 0);
        worst = std::max(worst, (ours[j].translation() - theirs[k].translation()).norm());
      }
    }
    EXPECT_LT(worst, 1e-5) << name;  // float32 keys
    EXPECT_FLOAT_EQ(back->times_s.front(), 0.0f);
  }
}

TEST(GltfReader, RefusesUrisOutsideTheFolder) {
  const std::string path = ::testing::TempDir() + "/evil.gltf";
  ASSERT_TRUE(WriteFileAtomically(path, R"({"asset":{"version":"2.0"},"buffers":[{"uri":"../../etc/passwd","byteLength":4}]})").ok());
  auto r = exporters::ReadGltfClip(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("leaves the file's folder"), std::string::npos);
}

}  // namespace
}  // namespace gaitlift
