#include "gaitlift/anim/skeleton.h"

#include <cmath>
#include <set>

namespace gaitlift::anim {

int Skeleton::Find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<int> Skeleton::Children(int j) const {
  std::vector<int> c;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent == j) c.push_back(static_cast<int>(i));
  }
  return c;
}

bool Skeleton::IsLeaf(int j) const { return Children(j).empty(); }

Status Skeleton::Validate() const {
  if (joints.empty()) return InvalidArgument("skeleton: no joints");
  std::set<std::string> names;
  for (size_t i = 0; i < joints.size(); ++i) {
    const SkeletonJoint& j = joints[i];
    if (j.name.empty()) return InvalidArgument("skeleton: joint " + std::to_string(i) + " has no name");
    for (char c : j.name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != ':') {
        return InvalidArgument("skeleton: joint name '" + j.name + "' has characters other than A-Z a-z 0-9 _ :");
      }
    }
    if (!names.insert(j.name).second) return InvalidArgument("skeleton: joint name '" + j.name + "' is used twice");
    if ((i == 0) != (j.parent < 0)) return InvalidArgument("skeleton: joint 0 must be the only root");
    if (j.parent >= static_cast<int>(i)) return InvalidArgument("skeleton: joint '" + j.name + "' comes before its parent");
    if (!j.rest_offset_m.allFinite() || !j.end_offset_m.allFinite() || !j.rest_rotation.coeffs().allFinite() ||
        std::abs(j.rest_rotation.norm() - 1.0) > 1e-6) {
      return InvalidArgument("skeleton: joint '" + j.name + "' has a non-finite offset");
    }
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    if (IsLeaf(static_cast<int>(i)) && joints[i].end_offset_m.norm() <= 0) {
      return InvalidArgument("skeleton: leaf joint '" + joints[i].name + "' needs a non-zero end offset");
    }
  }
  return Status::Ok();
}

Status AnimationClip::Validate(const Skeleton& skeleton) const {
  if (!(frame_time_s > 0) || !std::isfinite(frame_time_s)) return InvalidArgument("clip: frame time must be > 0");
  if (root_translation_m.empty()) return InvalidArgument("clip: no frames");
  if (local_rotation.size() != root_translation_m.size()) return Internal("clip: rotation and translation frame counts differ");
  for (size_t f = 0; f < local_rotation.size(); ++f) {
    if (!root_translation_m[f].allFinite()) return InvalidArgument("clip: frame " + std::to_string(f) + ": root translation not finite");
    if (local_rotation[f].size() != skeleton.joints.size()) return Internal("clip: joint count differs from the skeleton");
    for (const Eigen::Quaterniond& q : local_rotation[f]) {
      if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
        return InvalidArgument("clip: frame " + std::to_string(f) + ": rotation is not a unit quaternion");
      }
    }
  }
  for (const auto& [j, offsets] : joint_offset_m) {
    if (j <= 0 || j >= static_cast<int>(skeleton.joints.size()))
      return Internal("clip: a moved joint is the root or unknown");
    if (offsets.size() != root_translation_m.size())
      return Internal("clip: a moved joint's offsets differ in frame count");
    for (const Eigen::Vector3d& o : offsets) {
      if (!o.allFinite()) return InvalidArgument("clip: joint '" + skeleton.joints[j].name + "': offset not finite");
    }
  }
  return Status::Ok();
}

void RestWorldTransforms(const Skeleton& skeleton, std::vector<Eigen::Isometry3d>* out) {
  out->resize(skeleton.joints.size());
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = skeleton.joints[j].rest_rotation.normalized().toRotationMatrix();
    local.translation() = skeleton.joints[j].rest_offset_m;
    const int p = skeleton.joints[j].parent;
    (*out)[j] = p < 0 ? local : (*out)[p] * local;
  }
}

void WorldTransforms(const Skeleton& skeleton, const AnimationClip& clip, size_t frame,
                     std::vector<Eigen::Isometry3d>* out) {
  out->resize(skeleton.joints.size());
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = clip.local_rotation[frame][j].toRotationMatrix();
    local.translation() = skeleton.joints[j].rest_offset_m + (j == 0 ? clip.root_translation_m[frame] : Eigen::Vector3d::Zero());
    if (!clip.joint_offset_m.empty()) {
      const auto moved = clip.joint_offset_m.find(static_cast<int>(j));
      if (moved != clip.joint_offset_m.end()) local.translation() = moved->second[frame];
    }
    const int p = skeleton.joints[j].parent;
    (*out)[j] = p < 0 ? local : (*out)[p] * local;
  }
}

}  // namespace gaitlift::anim
