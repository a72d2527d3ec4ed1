#include "gaitlift/io/skeleton_loader.h"

#include <Eigen/Dense>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

namespace gaitlift::io {
namespace {

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return e;
}

std::string Sanitise(const std::string& name, size_t index) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':') ? c : '_';
  return out.empty() ? "joint" + std::to_string(index) : out;
}

}  // namespace

StatusOr<anim::Skeleton> LoadSkeleton(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return IoError(path + ": cannot open (no such file)");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode) {
    return InvalidArgument(path + ": assimp cannot read it as a skeleton (" + std::string(importer.GetErrorString()) + ")");
  }
  // Bone names from the skinned meshes.
  std::set<std::string> bones;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b) bones.insert(scene->mMeshes[m]->mBones[b]->mName.C_Str());
  }
  std::map<const aiNode*, const aiNode*> parent;
  std::map<const aiNode*, Eigen::Matrix4d> global;
  std::vector<const aiNode*> order;  // Depth first.
  std::function<void(const aiNode*, const aiNode*, const Eigen::Matrix4d&)> walk =
      [&](const aiNode* n, const aiNode* p, const Eigen::Matrix4d& g) {
        const Eigen::Matrix4d G = g * ToEigen(n->mTransformation);
        parent[n] = p;
        global[n] = G;
        order.push_back(n);
        for (unsigned c = 0; c < n->mNumChildren; ++c) walk(n->mChildren[c], n, G);
      };
  walk(scene->mRootNode, nullptr, Eigen::Matrix4d::Identity());
  std::set<const aiNode*> joints;
  if (!bones.empty()) {
    std::vector<const aiNode*> bone_nodes;
    for (const aiNode* n : order) {
      if (bones.count(n->mName.C_Str())) bone_nodes.push_back(n);
    }
    // Ancestors of every bone up to their lowest common ancestor.
    auto ancestors = [&](const aiNode* n) {
      std::vector<const aiNode*> a;
      for (; n; n = parent[n]) a.push_back(n);
      return a;
    };
    std::vector<const aiNode*> common = ancestors(bone_nodes.front());
    for (const aiNode* b : bone_nodes) {
      const std::vector<const aiNode*> a = ancestors(b);
      const std::set<const aiNode*> s(a.begin(), a.end());
      std::vector<const aiNode*> keep;
      for (const aiNode* c : common) {
        if (s.count(c)) keep.push_back(c);
      }
      common = keep;
    }
    const aiNode* lca = common.empty() ? scene->mRootNode : common.front();
    for (const aiNode* b : bone_nodes) {
      for (const aiNode* n = b; n; n = parent[n]) {
        joints.insert(n);
        if (n == lca) break;
      }
    }
  } else {
    for (const aiNode* n : order) {
      if (n != scene->mRootNode || n->mNumChildren == 0) joints.insert(n);
    }
  }
  if (joints.empty()) return InvalidArgument(path + ": no joints found");
  if (joints.size() > 1024) return InvalidArgument(path + ": more than 1024 joints");
  anim::Skeleton sk;
  std::map<const aiNode*, int> index;
  std::vector<Eigen::Matrix3d> rot;
  std::vector<Eigen::Vector3d> pos;
  for (const aiNode* n : order) {
    if (!joints.count(n)) continue;
    const Eigen::Matrix4d& G = global[n];
    // Orthonormal rotation of the global transform (scale removed).
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(G.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) R = -R;
    const Eigen::Vector3d P = G.topRightCorner<3, 1>();
    const aiNode* p = parent[n];
    while (p && !index.count(p)) p = parent[p];
    anim::SkeletonJoint j;
    j.name = Sanitise(n->mName.C_Str(), sk.joints.size());
    for (const auto& other : sk.joints) {
      if (other.name == j.name) j.name += "_" + std::to_string(sk.joints.size());
    }
    if (p) {
      const int pi = index[p];
      j.parent = pi;
      j.rest_offset_m = rot[pi].transpose() * (P - pos[pi]);
      j.rest_rotation = Eigen::Quaterniond(rot[pi].transpose() * R).normalized();
    } else {
      if (!sk.joints.empty()) return InvalidArgument(path + ": the joints do not form one tree");
      j.parent = -1;
      j.rest_offset_m = P;
      j.rest_rotation = Eigen::Quaterniond(R).normalized();
    }
    index[n] = static_cast<int>(sk.joints.size());
    rot.push_back(R);
    pos.push_back(P);
    sk.joints.push_back(j);
  }
  // Leaf tips: the first child node that is not a joint (a bone's tail,
  // "*_end" in Blender exports, a BVH End Site), else a quarter of the bone on.
  std::map<int, const aiNode*> node_of;
  for (const auto& [n, i] : index) node_of[i] = n;
  for (size_t j = 0; j < sk.joints.size(); ++j) {
    if (!sk.IsLeaf(static_cast<int>(j))) continue;
    const aiNode* n = node_of[static_cast<int>(j)];
    Eigen::Vector3d tip = Eigen::Vector3d::Constant(NAN);
    for (unsigned c = 0; c < n->mNumChildren; ++c) {
      const Eigen::Vector3d q = global[n->mChildren[c]].topRightCorner<3, 1>();
      if ((q - pos[j]).norm() > 1e-9) {
        tip = q;
        break;
      }
    }
    if (!tip.allFinite()) {
      const int p = sk.joints[j].parent;
      Eigen::Vector3d dir = p >= 0 ? Eigen::Vector3d(pos[j] - pos[p]) : Eigen::Vector3d(0, 0.05, 0);
      if (dir.norm() < 1e-9) dir = Eigen::Vector3d(0, 0.01, 0);
      tip = pos[j] + 0.25 * dir;
    }
    sk.joints[j].end_offset_m = rot[j].transpose() * (tip - pos[j]);
  }
  GAITLIFT_RETURN_IF_ERROR(sk.Validate().WithPrefix(path));
  return sk;
}

}  // namespace gaitlift::io
