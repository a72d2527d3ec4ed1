#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "gaitlift/core/text.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gltf_model.h"

namespace gaitlift::exporters {

StatusOr<GltfClip> ReadGltfClip(const std::string& path) {
  tinygltf::Model m;
  GAITLIFT_RETURN_IF_ERROR(LoadGltfModel(path, &m));
  if (m.skins.empty()) return InvalidArgument(path + ": no skin; expected a skinned avatar with joints");
  if (m.animations.empty()) return InvalidArgument(path + ": no animation");
  const tinygltf::Skin& skin = m.skins[0];
  const int nn = static_cast<int>(m.nodes.size());
  std::vector<int> parent(nn, -1);
  for (int i = 0; i < nn; ++i) {
    for (int c : m.nodes[i].children) {
      if (c < 0 || c >= nn || parent[c] >= 0) return InvalidArgument(path + ": node hierarchy is not a tree");
      parent[c] = i;
    }
  }
  // Joints in an order where parents come first.
  std::map<int, int> joint_of_node;
  std::vector<int> order;
  std::vector<bool> done(skin.joints.size(), false);
  for (size_t pass = 0; pass < skin.joints.size() && order.size() < skin.joints.size(); ++pass) {
    for (size_t k = 0; k < skin.joints.size(); ++k) {
      if (done[k]) continue;
      const int node = skin.joints[k];
      if (node < 0 || node >= nn) return InvalidArgument(path + ": skin joint out of range");
      int p = parent[node];
      while (p >= 0 && std::find(skin.joints.begin(), skin.joints.end(), p) == skin.joints.end()) p = parent[p];
      if (p >= 0 && !joint_of_node.count(p)) continue;
      joint_of_node[node] = static_cast<int>(order.size());
      order.push_back(node);
      done[k] = true;
    }
  }
  if (order.size() != skin.joints.size()) return InvalidArgument(path + ": skin joints form a cycle");
  GltfClip out;
  for (size_t k = 0; k < order.size(); ++k) {
    const tinygltf::Node& node = m.nodes[order[k]];
    anim::SkeletonJoint j;
    j.name = node.name.empty() ? "joint" + std::to_string(k) : node.name;
    int p = parent[order[k]];
    while (p >= 0 && !joint_of_node.count(p)) p = parent[p];
    j.parent = p >= 0 ? joint_of_node[p] : -1;
    if (node.translation.size() == 3 && k > 0) j.rest_offset_m = {node.translation[0], node.translation[1], node.translation[2]};
    if (node.rotation.size() == 4) {
      const Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      if (q.norm() > 1e-6) j.rest_rotation = q.normalized();
    }
    out.skeleton.joints.push_back(j);
  }
  // Animation channels.
  const tinygltf::Animation& a = m.animations[0];
  const size_t J = order.size();
  std::vector<std::vector<float>> rot(J), trans(J);
  std::vector<float> times;
  for (const tinygltf::AnimationChannel& c : a.channels) {
    if (c.sampler < 0 || c.sampler >= static_cast<int>(a.samplers.size())) return InvalidArgument(path + ": channel sampler out of range");
    if (!joint_of_node.count(c.target_node)) continue;
    const int j = joint_of_node[c.target_node];
    const tinygltf::AnimationSampler& s = a.samplers[c.sampler];
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<float> in, ReadAccessor(m, s.input, 1, path + ": animation input"));
    if (times.empty()) times = in;
    if (in != times) return InvalidArgument(path + ": animation channels use different key times; expected one shared time base");
    if (c.target_path == "rotation") {
      GAITLIFT_ASSIGN_OR_RETURN(rot[j], ReadAccessor(m, s.output, 4, path + ": rotation keys"));
      if (rot[j].size() != 4 * in.size()) return InvalidArgument(path + ": rotation keys and times differ in count");
    } else if (c.target_path == "translation") {
      GAITLIFT_ASSIGN_OR_RETURN(trans[j], ReadAccessor(m, s.output, 3, path + ": translation keys"));
      if (trans[j].size() != 3 * in.size()) return InvalidArgument(path + ": translation keys and times differ in count");
    }
  }
  if (times.empty()) return InvalidArgument(path + ": the animation drives no skin joint");
  out.times_s = times;
  const size_t n = times.size();
  out.clip.frame_time_s = n > 1 ? (static_cast<double>(times.back()) - times.front()) / static_cast<double>(n - 1) : 1.0 / 30.0;
  out.clip.root_translation_m.resize(n);
  out.clip.local_rotation.assign(n, std::vector<Eigen::Quaterniond>(J, Eigen::Quaterniond::Identity()));
  for (size_t f = 0; f < n; ++f) {
    const tinygltf::Node& root = m.nodes[order[0]];
    Eigen::Vector3d t = root.translation.size() == 3 ? Eigen::Vector3d(root.translation[0], root.translation[1], root.translation[2])
                                                     : Eigen::Vector3d::Zero();
    if (!trans[0].empty()) t = Eigen::Vector3d(trans[0][3 * f], trans[0][3 * f + 1], trans[0][3 * f + 2]);
    out.clip.root_translation_m[f] = t;
    for (size_t j = 0; j < J; ++j) {
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      const tinygltf::Node& node = m.nodes[order[j]];
      if (!rot[j].empty()) {
        q = Eigen::Quaterniond(rot[j][4 * f + 3], rot[j][4 * f], rot[j][4 * f + 1], rot[j][4 * f + 2]);
      } else if (node.rotation.size() == 4) {
        q = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      }
      if (q.norm() < 1e-6) return InvalidArgument(path + ": a rotation key is zero");
      out.clip.local_rotation[f][j] = q.normalized();
    }
  }
  for (size_t j = 0; j < J; ++j) {
    if (!out.skeleton.IsLeaf(static_cast<int>(j))) continue;
    // A child node that is not a joint gives the tip; else a default.
    out.skeleton.joints[j].end_offset_m = Eigen::Vector3d(0, 0.05, 0);
    for (int c : m.nodes[order[j]].children) {
      if (joint_of_node.count(c) || m.nodes[c].translation.size() != 3) continue;
      const Eigen::Vector3d t(m.nodes[c].translation[0], m.nodes[c].translation[1], m.nodes[c].translation[2]);
      if (t.norm() > 0) out.skeleton.joints[j].end_offset_m = t;
      break;
    }
  }
  return out;
}

}  // namespace gaitlift::exporters
