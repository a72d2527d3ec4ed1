// Artists' rigs (RobotExpressive: IK feet parented to the root, pole targets, 14 clips; CesiumMan: a textured
// skin under a Z-up wrapper with matrices) driven by a real walk: the rig's file comes back whole with the walk
// added, the IK targets follow the legs, planted feet hold still, and the BVH of a rig with IK targets reads
// back with the same joints.
#include "gaitlift/exporters/gltf_rig.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gaitlift/core/atomic_file.h"
#include "gaitlift/exporters/bvh_exporter.h"
#include "gaitlift/io/bvh_document.h"
#include "gaitlift/retarget/retargeter.h"
#include "gaitlift/synth/mocap_joints.h"
#include "test_data.h"

namespace gaitlift {
namespace {

JointTrajectories3d Walk(const char* clip = "mocap/cmu_ccrig_007_04.bvh") {
  auto doc = io::bvh::ReadBvh(test::DataFile(clip));
  EXPECT_TRUE(doc.ok());
  synth::MocapReport mr;
  auto joints = synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  EXPECT_TRUE(joints.ok());
  return *joints;
}

struct Driven {
  exporters::GltfRig rig;
  retarget::RigMap map;
  anim::AnimationClip clip;
  retarget::RetargetReport report;
};

Driven Drive(const char* rig_file, const JointTrajectories3d& joints) {
  auto rig = exporters::GltfRig::Load(test::DataFile(rig_file));
  EXPECT_TRUE(rig.ok()) << rig.status().message();
  auto map = retarget::MapRig(rig->skeleton(), "");
  EXPECT_TRUE(map.ok()) << map.status().message();
  retarget::RetargetReport rr;
  auto clip = retarget::RetargetToRig(joints, rig->skeleton(), *map, &rr);
  EXPECT_TRUE(clip.ok()) << clip.status().message();
  return {std::move(*rig), *map, *clip, rr};
}

std::string Temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gaitlift_rig_test_" + name)).string();
}

TEST(GltfRig, WritesTheRigBackWholeWithTheWalkAdded) {
  const JointTrajectories3d walk = Walk();
  for (const char* file : {"gltf/RobotExpressive.glb", "gltf/CesiumMan.glb"}) {
    Driven d = Drive(file, walk);
    const exporters::GltfRigContents before = d.rig.contents();
    for (const std::string ext : {".glb", ".gltf"}) {
      const std::string out = Temp(std::filesystem::path(file).stem().string() + ext);
      auto files = d.rig.Format(d.clip, out, exporters::GltfRigExportOptions());
      ASSERT_TRUE(files.ok()) << files.status().message();
      ASSERT_EQ(files->size(), ext == ".glb" ? 1u : 2u);  // A .gltf has its .bin.
      for (const PendingFile& p : *files) ASSERT_TRUE(WriteFileAtomically(p.path, p.content).ok());
      auto back = exporters::GltfRig::Load(out);
      ASSERT_TRUE(back.ok()) << back.status().message();
      const exporters::GltfRigContents after = back->contents();
      EXPECT_EQ(after.meshes, before.meshes) << file;
      EXPECT_EQ(after.materials, before.materials) << file;
      EXPECT_EQ(after.textures, before.textures) << file;
      EXPECT_EQ(after.images, before.images) << file;
      EXPECT_EQ(after.skins, before.skins) << file;
      EXPECT_EQ(after.nodes, before.nodes) << file;
      EXPECT_EQ(after.animations, before.animations + 1) << file;
      ASSERT_EQ(back->skeleton().joints.size(), d.rig.skeleton().joints.size());
      for (size_t j = 0; j < back->skeleton().joints.size(); ++j) {
        EXPECT_EQ(back->skeleton().joints[j].name, d.rig.skeleton().joints[j].name);
      }
      for (const PendingFile& p : *files) std::filesystem::remove(p.path);
    }
    // Replacing: only the walk is left.
    exporters::GltfRigExportOptions only;
    only.replace_clips = true;
    const std::string out = Temp("only.glb");
    auto files = d.rig.Format(d.clip, out, only);
    ASSERT_TRUE(files.ok());
    ASSERT_TRUE(WriteFileAtomically(files->front().path, files->front().content).ok());
    EXPECT_EQ(exporters::GltfRig::Load(out)->contents().animations, 1u);
    std::filesystem::remove(out);
  }
}

TEST(GltfRig, IkFeetFollowTheAnklesAndPolesStayInFrontOfTheKnees) {
  Driven d = Drive("gltf/RobotExpressive.glb", Walk());
  const anim::Skeleton& sk = d.rig.skeleton();
  ASSERT_GE(d.map.ik_foot[0], 0);
  ASSERT_GE(d.map.pole[0], 0);
  EXPECT_EQ(sk.joints[d.map.ik_foot[0]].name, "FootL");
  EXPECT_EQ(sk.joints[d.map.pole[1]].name, "PoleTargetR");
  std::vector<Eigen::Isometry3d> rest, w;
  anim::RestWorldTransforms(sk, &rest);
  double worst = 0;
  for (size_t f = 0; f < d.clip.num_frames(); ++f) {
    anim::WorldTransforms(sk, d.clip, f, &w);
    for (int s = 0; s < 2; ++s) {
      const int shank = d.map.leg[s], foot = d.map.ik_foot[s];
      const Eigen::Vector3d tip = w[shank] * sk.joints[shank].end_offset_m;
      const Eigen::Vector3d rest_tip = rest[shank] * sk.joints[shank].end_offset_m;
      // The foot target keeps its rest distance from the shank's tip (a few mm on this rig).
      worst = std::max(worst,
                       std::abs((w[foot].translation() - tip).norm() - (rest[foot].translation() - rest_tip).norm()));
      // The pole target is on the knee's front side: as far ahead of the knee as it is at rest, give or take.
      const Eigen::Vector3d knee = w[shank].translation();
      EXPECT_LT(std::abs((w[d.map.pole[s]].translation() - knee).norm() -
                         (rest[d.map.pole[s]].translation() - rest[shank].translation()).norm()),
                1e-6);
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(GltfRig, PlantedFeetHoldStill) {
  const JointTrajectories3d walk = Walk();
  Driven d = Drive("gltf/CesiumMan.glb", walk);
  const anim::Skeleton& sk = d.rig.skeleton();
  ASSERT_EQ(d.report.contact.size(), walk.num_frames());
  ASSERT_GT(d.report.locked_runs, 3u);
  std::vector<Eigen::Isometry3d> w;
  double rig_leg = 0;
  anim::RestWorldTransforms(sk, &w);
  rig_leg = (w[d.map.leg[0]].translation() - w[d.map.up_leg[0]].translation()).norm() +
            (w[d.map.foot[0]].translation() - w[d.map.leg[0]].translation()).norm();
  double slide = 0;
  for (int s = 0; s < 2; ++s) {
    Eigen::Vector3d start;
    for (size_t f = 0; f < d.clip.num_frames(); ++f) {
      if (!d.report.contact[f][s]) continue;
      anim::WorldTransforms(sk, d.clip, f, &w);
      const Eigen::Vector3d at = w[d.map.foot[s]].translation();
      if (f == 0 || !d.report.contact[f - 1][s]) start = at;
      slide = std::max(slide, std::hypot(at.x() - start.x(), at.z() - start.z()));
    }
  }
  // Held to within 1 % of the leg (1 cm on a person) over every stance; the subject's own ankle moves more.
  EXPECT_LT(slide, 0.01 * rig_leg);
}

TEST(GltfRig, TheMeshIsPosedAsTheSkeleton) {
  // Two frames whose only difference is the root moving up by 0.25: the lowest vertex moves up by as much.
  Driven d = Drive("gltf/RobotExpressive.glb", Walk());
  anim::AnimationClip two = d.clip;
  two.root_translation_m.resize(2);
  two.local_rotation.resize(2);
  for (auto& [j, offsets] : two.joint_offset_m) offsets.resize(2);
  two.local_rotation[1] = two.local_rotation[0];
  for (auto& [j, offsets] : two.joint_offset_m) offsets[1] = offsets[0];
  two.root_translation_m[1] = two.root_translation_m[0] + Eigen::Vector3d(0, 0.25, 0);
  std::string why;
  const std::vector<double> low = d.rig.LowestMeshPoint(two, {0, 1}, &why);
  ASSERT_EQ(low.size(), 2u) << why;
  EXPECT_NEAR(low[1] - low[0], 0.25, 1e-9);
}

TEST(FootContacts, AWalkPlantsEachFootAboutHalfTheTimeAndABeltHardlyEver) {
  const JointTrajectories3d walk = Walk();
  const double dt = walk.times_s[1] - walk.times_s[0];
  const auto contact = retarget::DetectFootContacts(walk, dt);
  ASSERT_EQ(contact.size(), walk.num_frames());
  for (int s = 0; s < 2; ++s) {
    size_t down = 0;
    for (const auto& c : contact) down += c[s];
    EXPECT_GT(down, walk.num_frames() * 35 / 100) << s;
    EXPECT_LT(down, walk.num_frames() * 80 / 100) << s;
  }
  // The same walk on a treadmill: everything carried back at the walking speed, so the hips stay in place and
  // the stance foot moves with the belt.
  JointTrajectories3d belt = walk;
  const size_t n = walk.num_frames();
  auto mid_hip = [&](size_t f) { return 0.5 * (walk.at(f, Joint::kLHip) + walk.at(f, Joint::kRHip)); };
  Eigen::Vector3d v = (mid_hip(n - 1) - mid_hip(0)) / (walk.times_s[n - 1] - walk.times_s[0]);
  v.y() = 0;
  ASSERT_GT(v.norm(), 0.8);  // A walk.
  for (size_t f = 0; f < n; ++f) {
    for (auto& p : belt.positions[f]) p -= v * (walk.times_s[f] - walk.times_s[0]);
  }
  size_t planted = 0;
  for (const auto& c : retarget::DetectFootContacts(belt, dt)) planted += c[0] + c[1];
  EXPECT_LT(planted,
            n / 8);  // Of 2n foot-frames (a walk plants about n): a few where a foot turns at the belt's speed.
}

TEST(BvhExport, ARigsIkTargetsReadBackWhereTheyAre) {
  Driven d = Drive("gltf/RobotExpressive.glb", Walk());
  auto text = exporters::FormatBvh(d.rig.skeleton(), d.clip, exporters::BvhExportOptions());
  ASSERT_TRUE(text.ok()) << text.status().message();
  auto doc = io::bvh::ParseBvh(*text, "robot.bvh");
  ASSERT_TRUE(doc.ok()) << doc.status().message();
  std::vector<Eigen::Isometry3d> ours, theirs;
  for (io::bvh::PositionReading reading :
       {io::bvh::PositionReading::kAddToOffset, io::bvh::PositionReading::kReplaceOffset}) {
    double worst = 0;
    for (size_t f = 0; f < d.clip.num_frames(); f += 7) {
      anim::WorldTransforms(d.rig.skeleton(), d.clip, f, &ours);
      io::bvh::GlobalTransforms(*doc, static_cast<long long>(f), reading, &theirs);
      for (int j : {d.map.ik_foot[0], d.map.ik_foot[1], d.map.pole[0], d.map.up_leg[1]}) {
        const int k = doc->Find(d.rig.skeleton().joints[j].name);
        ASSERT_GE(k, 0);
        worst = std::max(worst, (ours[j].translation() - theirs[k].translation()).norm());
      }
    }
    EXPECT_LT(worst, 1e-5) << io::bvh::PositionReadingName(reading);
  }
}

}  // namespace
}  // namespace gaitlift
