// Skeleton and animation clip: what retargeting makes and exporters write.
//
// A skeleton is a joint hierarchy with rest offsets (metres, parent frame);
// in the rest pose every local rotation is identity, so rest world axes are
// the world axes (+Y up, the figure facing +Z, its left at +X). A clip holds
// per frame the root translation (world, metres) and every joint's local
// rotation. World transform of joint j: T(parent) * T(offset_j [+ root
// translation]) * R_j.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift::anim {

struct SkeletonJoint {
  std::string name;
  int parent = -1;                                  // -1 for the root (joint 0 only).
  Eigen::Vector3d rest_offset_m = Eigen::Vector3d::Zero();  // From the parent, parent axes.
  Eigen::Vector3d end_offset_m = Eigen::Vector3d::Zero();   // Leaf tip (BVH End Site), if a leaf.
  // Rest (bind) rotation in the parent frame: identity for gaitlift's own
  // avatar, whatever a loaded rig has. Clip rotations are full local
  // rotations (they include it); it only shapes the glTF bind pose.
  Eigen::Quaterniond rest_rotation = Eigen::Quaterniond::Identity();
};

// Rules (Validate): at least one joint; joint 0 is the only root; parents
// precede children; names unique, non-empty, of [A-Za-z0-9_:]; offsets finite;
// every leaf has a non-zero end offset.
struct Skeleton {
  std::vector<SkeletonJoint> joints;
  int Find(const std::string& name) const;
  std::vector<int> Children(int j) const;
  bool IsLeaf(int j) const;
  Status Validate() const;
};

// Rules (Validate): frame_time_s > 0; at least one frame; every frame has one
// unit quaternion per joint; moved joints are not the root and have one
// offset per frame; all values finite.
struct AnimationClip {
  double frame_time_s = 1.0 / 30.0;
  std::vector<Eigen::Vector3d> root_translation_m;             // [frame], world.
  std::vector<std::vector<Eigen::Quaterniond>> local_rotation;  // [frame][joint].
  // Joints other than the root that the clip also moves (IK targets and pole
  // bones of an artist's rig): joint -> [frame] offset from the parent,
  // parent axes, in place of its rest offset.
  std::map<int, std::vector<Eigen::Vector3d>> joint_offset_m;
  size_t num_frames() const { return root_translation_m.size(); }
  Status Validate(const Skeleton& skeleton) const;
};

// World transforms of every joint in the rest pose (offsets and rest rotations).
void RestWorldTransforms(const Skeleton& skeleton, std::vector<Eigen::Isometry3d>* world_from_joint);

// World transforms of every joint at a frame.
void WorldTransforms(const Skeleton& skeleton, const AnimationClip& clip, size_t frame,
                     std::vector<Eigen::Isometry3d>* world_from_joint);

}  // namespace gaitlift::anim
