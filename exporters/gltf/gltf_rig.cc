#include "gaitlift/exporters/gltf_rig.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "gaitlift/core/text.h"
#include "gltf_model.h"

namespace gaitlift::exporters {
namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

Eigen::Affine3d LocalOf(const tinygltf::Node& n) {
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) a.matrix()(r, c) = n.matrix[4 * c + r];  // Column-major.
    }
    return a;
  }
  if (n.translation.size() == 3)
    a.translation() = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4) {
    const Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (q.norm() > 1e-9) a.linear() = q.normalized().toRotationMatrix();
  }
  if (n.scale.size() == 3) a.linear() = a.linear() * Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]).asDiagonal();
  return a;
}

// The rotation of a linear map (polar decomposition; a reflection's last axis is flipped).
Eigen::Matrix3d RotationOf(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) *= -1;
  return u * svd.matrixV().transpose();
}

std::string ValidName(const std::string& name, size_t node, std::set<std::string>* used) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':') ? c : '_';
  if (s.empty()) s = "node" + std::to_string(node);
  std::string unique = s;
  for (int k = 2; used->count(unique); ++k) unique = s + "_" + std::to_string(k);
  used->insert(unique);
  return unique;
}

// One mesh vertex as the rig binds it: up to four (node, weight) pairs with
// the skin's inverse bind matrix folded in, or one rigid node.
struct BoundVertex {
  Eigen::Vector3d position;
  int nodes[4] = {-1, -1, -1, -1};
  float weights[4] = {0, 0, 0, 0};
  Eigen::Matrix4d* bind[4] = {nullptr, nullptr, nullptr, nullptr};
};

// The encoded bytes of an image a rig names by URI: a data: URI's (base64), or those of the file beside the rig
// (LoadGltfModel has refused URIs that leave its folder).
StatusOr<std::string> ImageBytes(const std::string& rig_path, const std::string& uri) {
  if (uri.rfind("data:", 0) == 0) {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos || uri.rfind(";base64", comma) == std::string::npos) {
      return InvalidArgument(rig_path + ": an image's data URI is not base64");
    }
    std::string out;
    unsigned buffer = 0;
    int bits = 0;
    for (size_t i = comma + 1; i < uri.size() && uri[i] != '='; ++i) {
      const char c = uri[i];
      const int v = c >= 'A' && c <= 'Z'   ? c - 'A'
                    : c >= 'a' && c <= 'z' ? c - 'a' + 26
                    : c >= '0' && c <= '9' ? c - '0' + 52
                    : c == '+'             ? 62
                    : c == '/'             ? 63
                                           : -1;
      if (v < 0) return InvalidArgument(rig_path + ": an image's data URI has a character that is not base64");
      buffer = (buffer << 6) | static_cast<unsigned>(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out += static_cast<char>((buffer >> bits) & 0xFF);
      }
    }
    return out;
  }
  std::string name;  // Percent-decoded.
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      name += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      name += uri[i];
    }
  }
  const std::filesystem::path file = std::filesystem::path(rig_path).parent_path() / name;
  auto bytes = ReadFileToString(file.string(), 512u << 20);
  if (!bytes.ok())
    return InvalidArgument(rig_path + ": image '" + uri + "' could not be read: " + bytes.status().message());
  return *bytes;
}

}  // namespace

struct GltfRig::Impl {
  std::string path;
  tinygltf::Model model;
  anim::Skeleton skeleton;
  std::vector<int> parent;         // Per node.
  std::vector<int> order;          // Every node, parents first.
  std::vector<int> joint_node;     // Per skeleton joint.
  std::vector<int> joint_of_node;  // Per node: its skeleton joint or -1.
  std::vector<Eigen::Affine3d> local_rest, world_rest;
  std::vector<Eigen::Matrix3d> stretch;  // Per node: world linear = world rotation * stretch.
  // The meshes' vertices, bound (read lazily: only the floor check needs them).
  mutable std::vector<Eigen::Matrix4d> binds;
  mutable std::vector<BoundVertex> vertices;
  mutable bool vertices_read = false;
  mutable std::string vertices_why;

  // World affine transforms of every node with the skeleton posed by `world` (a clip frame).
  void PoseNodes(const std::vector<Eigen::Isometry3d>& world, std::vector<Eigen::Affine3d>* out) const {
    out->resize(model.nodes.size());
    for (int n : order) {
      const int j = joint_of_node[n];
      if (j >= 0) {
        Eigen::Affine3d a = Eigen::Affine3d::Identity();
        a.linear() = world[j].linear() * stretch[n];
        a.translation() = world[j].translation();
        (*out)[n] = a;
      } else {
        (*out)[n] = parent[n] >= 0 ? Eigen::Affine3d((*out)[parent[n]] * local_rest[n]) : local_rest[n];
      }
    }
  }

  void ReadVertices() const;
};

void GltfRig::Impl::ReadVertices() const {
  vertices_read = true;
  size_t skipped = 0;
  std::string reason;
  // The nodes of the default scene (all nodes when there is none).
  std::vector<bool> shown(model.nodes.size(), model.scenes.empty());
  if (!model.scenes.empty()) {
    const int s =
        model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size()) ? model.defaultScene : 0;
    std::vector<int> stack(model.scenes[s].nodes.begin(), model.scenes[s].nodes.end());
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (n < 0 || n >= static_cast<int>(shown.size()) || shown[n]) continue;
      shown[n] = true;
      for (int c : model.nodes[n].children) stack.push_back(c);
    }
  }
  // Inverse bind matrices of every skin, stored once (vertices point at them).
  std::vector<std::vector<size_t>> skin_bind(model.skins.size());
  std::vector<Eigen::Matrix4d> all;
  for (size_t k = 0; k < model.skins.size(); ++k) {
    const tinygltf::Skin& skin = model.skins[k];
    std::vector<float> ibm;
    if (skin.inverseBindMatrices >= 0) {
      auto read = ReadAccessor(model, skin.inverseBindMatrices, 16, path + ": skin inverse bind matrices");
      if (read.ok() && read->size() == 16 * skin.joints.size()) ibm = *read;
    }
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
      if (!ibm.empty()) {
        for (int c = 0; c < 4; ++c) {
          for (int r = 0; r < 4; ++r) m(r, c) = ibm[16 * j + 4 * c + r];
        }
      }
      skin_bind[k].push_back(all.size());
      all.push_back(m);
    }
  }
  binds = std::move(all);
  for (size_t n = 0; n < model.nodes.size(); ++n) {
    const tinygltf::Node& node = model.nodes[n];
    if (!shown[n] || node.mesh < 0 || node.mesh >= static_cast<int>(model.meshes.size())) continue;
    const bool skinned = node.skin >= 0 && node.skin < static_cast<int>(model.skins.size());
    for (const tinygltf::Primitive& prim : model.meshes[node.mesh].primitives) {
      const auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end()) continue;
      auto p = ReadAccessor(model, pos->second, 3, path + ": mesh '" + model.meshes[node.mesh].name + "' positions");
      if (!p.ok() || prim.extensions.count("KHR_draco_mesh_compression")) {
        ++skipped;
        reason = p.ok() ? "Draco-compressed" : p.status().message();
        continue;
      }
      const size_t count = p->size() / 3;
      std::vector<float> joints, weights;
      if (skinned) {
        const auto ja = prim.attributes.find("JOINTS_0"), wa = prim.attributes.find("WEIGHTS_0");
        if (ja != prim.attributes.end() && wa != prim.attributes.end()) {
          auto jr = ReadAccessor(model, ja->second, 4, path + ": joints", true);
          auto wr = ReadAccessor(model, wa->second, 4, path + ": weights", true);
          if (jr.ok() && wr.ok() && jr->size() == 4 * count && wr->size() == 4 * count) {
            joints = std::move(*jr);
            weights = std::move(*wr);
          }
        }
        if (joints.empty()) {
          ++skipped;
          reason = "a skinned mesh without readable JOINTS_0/WEIGHTS_0";
          continue;
        }
      }
      const tinygltf::Skin* skin = skinned ? &model.skins[node.skin] : nullptr;
      for (size_t i = 0; i < count; ++i) {
        BoundVertex v;
        v.position = Eigen::Vector3d((*p)[3 * i], (*p)[3 * i + 1], (*p)[3 * i + 2]);
        if (!skin) {
          v.nodes[0] = static_cast<int>(n);
          v.weights[0] = 1;
        } else {
          for (int k = 0; k < 4; ++k) {
            const size_t j = static_cast<size_t>(joints[4 * i + k]);
            if (weights[4 * i + k] <= 0 || j >= skin->joints.size()) continue;
            v.nodes[k] = skin->joints[j];
            v.weights[k] = weights[4 * i + k];
            v.bind[k] = &binds[skin_bind[node.skin][j]];
          }
        }
        vertices.push_back(v);
      }
    }
  }
  if (vertices.empty()) {
    vertices_why = skipped ? "its meshes could not be read (" + reason + ")" : "it has no mesh in its scene";
  }
}

GltfRig::GltfRig(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GltfRig::GltfRig(GltfRig&&) noexcept = default;
GltfRig& GltfRig::operator=(GltfRig&&) noexcept = default;
GltfRig::~GltfRig() = default;

const anim::Skeleton& GltfRig::skeleton() const { return impl_->skeleton; }

GltfRigContents GltfRig::contents() const {
  const tinygltf::Model& m = impl_->model;
  return {m.meshes.size(), m.materials.size(),  m.textures.size(), m.images.size(),
          m.skins.size(),  m.animations.size(), m.nodes.size()};
}

StatusOr<GltfRig> GltfRig::Load(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  tinygltf::Model& m = impl->model;
  GAITLIFT_RETURN_IF_ERROR(LoadGltfModel(path, &m));
  if (m.skins.empty())
    return InvalidArgument(path + ": no skin; expected a rigged character (a skinned mesh with joints)");
  const int nn = static_cast<int>(m.nodes.size());
  impl->parent.assign(nn, -1);
  for (int i = 0; i < nn; ++i) {
    for (int c : m.nodes[i].children) {
      if (c < 0 || c >= nn || impl->parent[c] >= 0 || c == i)
        return InvalidArgument(path + ": node hierarchy is not a tree");
      impl->parent[c] = i;
    }
  }
  // Every node, parents first.
  for (int i = 0; i < nn; ++i) {
    if (impl->parent[i] >= 0) continue;
    std::vector<int> stack = {i};
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      impl->order.push_back(n);
      for (auto c = m.nodes[n].children.rbegin(); c != m.nodes[n].children.rend(); ++c) stack.push_back(*c);
    }
  }
  if (static_cast<int>(impl->order.size()) != nn) return InvalidArgument(path + ": node hierarchy has a cycle");
  impl->local_rest.resize(nn);
  impl->world_rest.resize(nn);
  impl->stretch.resize(nn);
  std::vector<Eigen::Matrix3d> rotation(nn);
  for (int n : impl->order) {
    impl->local_rest[n] = LocalOf(m.nodes[n]);
    if (!impl->local_rest[n].matrix().allFinite())
      return InvalidArgument(path + ": node " + std::to_string(n) + ": transform not finite");
    const int p = impl->parent[n];
    impl->world_rest[n] = p >= 0 ? Eigen::Affine3d(impl->world_rest[p] * impl->local_rest[n]) : impl->local_rest[n];
    rotation[n] = RotationOf(impl->world_rest[n].linear());
    impl->stretch[n] = rotation[n].transpose() * impl->world_rest[n].linear();
    if (std::abs(impl->world_rest[n].linear().determinant()) < 1e-18) {
      return InvalidArgument(path + ": node '" + m.nodes[n].name + "' has a zero scale");
    }
  }
  // The skeleton: every skin's joints, and the nodes between them and their common root.
  std::vector<bool> in(nn, false);
  std::vector<int> depth(nn, 0);
  for (int n : impl->order) depth[n] = impl->parent[n] >= 0 ? depth[impl->parent[n]] + 1 : 0;
  int root = -1;
  for (const tinygltf::Skin& skin : m.skins) {
    for (int j : skin.joints) {
      if (j < 0 || j >= nn) return InvalidArgument(path + ": skin joint out of range");
      if (root < 0) {
        root = j;
        continue;
      }
      int a = root, b = j;
      while (depth[a] > depth[b]) a = impl->parent[a];
      while (depth[b] > depth[a]) b = impl->parent[b];
      while (a != b && a >= 0) {
        a = impl->parent[a];
        b = impl->parent[b];
      }
      if (a < 0) return InvalidArgument(path + ": the skins' joints have no common root node");
      root = a;
    }
  }
  if (root < 0) return InvalidArgument(path + ": its skins have no joints");
  for (const tinygltf::Skin& skin : m.skins) {
    for (int j : skin.joints) {
      for (int n = j; n >= 0 && !in[n]; n = n == root ? -1 : impl->parent[n]) in[n] = true;
    }
  }
  impl->joint_of_node.assign(nn, -1);
  std::set<std::string> used;
  for (int n : impl->order) {
    if (!in[n]) continue;
    anim::SkeletonJoint joint;
    joint.name = ValidName(m.nodes[n].name, static_cast<size_t>(n), &used);
    const Eigen::Vector3d at = impl->world_rest[n].translation();
    if (n == root) {
      joint.rest_offset_m = at;
      joint.rest_rotation = Eigen::Quaterniond(rotation[n]);
    } else {
      const int p = impl->parent[n];
      joint.parent = impl->joint_of_node[p];
      joint.rest_offset_m = rotation[p].transpose() * (at - impl->world_rest[p].translation());
      joint.rest_rotation = Eigen::Quaterniond(rotation[p].transpose() * rotation[n]);
    }
    joint.rest_rotation.normalize();
    impl->joint_of_node[n] = static_cast<int>(impl->skeleton.joints.size());
    impl->joint_node.push_back(n);
    impl->skeleton.joints.push_back(joint);
  }
  // Leaf tips: a child node that is no joint (a bone's end), else a quarter of the bone along it.
  for (size_t j = 0; j < impl->skeleton.joints.size(); ++j) {
    if (!impl->skeleton.IsLeaf(static_cast<int>(j))) continue;
    const int n = impl->joint_node[j];
    const Eigen::Vector3d at = impl->world_rest[n].translation();
    Eigen::Vector3d tip = Eigen::Vector3d::Zero();
    for (int c : m.nodes[n].children) {
      const Eigen::Vector3d d = impl->world_rest[c].translation() - at;
      if (d.norm() > 1e-9) {
        tip = d;
        break;
      }
    }
    if (tip.norm() <= 1e-9 && impl->parent[n] >= 0 && n != root)
      tip = 0.25 * (at - impl->world_rest[impl->parent[n]].translation());
    if (tip.norm() <= 1e-9) tip = Eigen::Vector3d(0, 0.05, 0);
    impl->skeleton.joints[j].end_offset_m = rotation[n].transpose() * tip;
  }
  if (Status s = impl->skeleton.Validate(); !s.ok()) return s.WithPrefix(path);
  return GltfRig(std::move(impl));
}

std::vector<double> GltfRig::LowestMeshPoint(const anim::AnimationClip& clip, const std::vector<size_t>& frames,
                                             std::string* why) const {
  if (!impl_->vertices_read) impl_->ReadVertices();
  std::vector<double> out;
  if (impl_->vertices.empty()) {
    *why = impl_->vertices_why;
    return out;
  }
  std::vector<Eigen::Isometry3d> world;
  std::vector<Eigen::Affine3d> nodes;
  for (size_t f : frames) {
    anim::WorldTransforms(impl_->skeleton, clip, f, &world);
    impl_->PoseNodes(world, &nodes);
    double lowest = INFINITY;
    for (const BoundVertex& v : impl_->vertices) {
      double y = 0, w = 0;
      for (int k = 0; k < 4 && v.nodes[k] >= 0; ++k) {
        const Eigen::Vector4d h(v.position.x(), v.position.y(), v.position.z(), 1.0);
        const Eigen::Vector4d bound = v.bind[k] ? Eigen::Vector4d(*v.bind[k] * h) : h;
        y += v.weights[k] * (nodes[v.nodes[k]] * bound.head<3>()).y();
        w += v.weights[k];
      }
      if (w > 0) lowest = std::min(lowest, y / w);
    }
    out.push_back(lowest);
  }
  return out;
}

StatusOr<std::vector<PendingFile>> GltfRig::Format(const anim::AnimationClip& clip, const std::string& path,
                                                   const GltfRigExportOptions& options) const {
  const std::string lower = ToLower(path);
  if (!EndsWith(lower, ".glb") && !EndsWith(lower, ".gltf"))
    return InvalidArgument(path + ": expected a .glb or .gltf file name");
  if (options.clip_name.empty()) return InvalidArgument("--clip-name: expected a name");
  const anim::Skeleton& sk = impl_->skeleton;
  GAITLIFT_RETURN_IF_ERROR(clip.Validate(sk));
  tinygltf::Model m = impl_->model;
  // All data in one buffer: the rig's buffers end to end, then its image files, then the clip.
  std::vector<unsigned char> data;
  std::vector<size_t> base;
  for (const tinygltf::Buffer& b : m.buffers) {
    while (data.size() % 8) data.push_back(0);
    base.push_back(data.size());
    data.insert(data.end(), b.data.begin(), b.data.end());
  }
  for (tinygltf::BufferView& v : m.bufferViews) {
    if (v.buffer < 0 || v.buffer >= static_cast<int>(base.size()))
      return InvalidArgument(impl_->path + ": a buffer view names no buffer");
    v.byteOffset += base[v.buffer];
    v.buffer = 0;
  }
  m.buffers.resize(1);
  m.buffers[0].data = std::move(data);
  m.buffers[0].uri.clear();
  BufferBuilder bb(&m);
  for (tinygltf::Image& image : m.images) {
    if (image.bufferView < 0) {
      GAITLIFT_ASSIGN_OR_RETURN(std::string bytes, ImageBytes(impl_->path, image.uri));
      if (image.mimeType.empty()) {
        const std::string uri = ToLower(image.uri);
        const auto* px = reinterpret_cast<const unsigned char*>(bytes.data());
        image.mimeType = bytes.size() > 4 && px[0] == 0x89 && px[1] == 'P'    ? "image/png"
                         : bytes.size() > 2 && px[0] == 0xFF && px[1] == 0xD8 ? "image/jpeg"
                         : EndsWith(uri, ".webp")                             ? "image/webp"
                         : EndsWith(uri, ".ktx2")                             ? "image/ktx2"
                                                                              : "image/png";
      }
      image.bufferView = bb.Add(bytes.data(), bytes.size(), 0);
      image.uri.clear();
    }
    image.image.clear();  // Decoded pixels: the encoded bytes are what is written.
  }
  // The clip: one time base, a rotation channel per joint, translations on the root and moved joints.
  const size_t n = clip.num_frames();
  std::vector<float> times(n);
  for (size_t f = 0; f < n; ++f) times[f] = static_cast<float>(static_cast<double>(f) * clip.frame_time_s);
  const int time_acc = bb.Accessor(bb.Add(times.data(), times.size() * 4, 0), kFloat, TINYGLTF_TYPE_SCALAR, n,
                                   {static_cast<double>(times.front())}, {static_cast<double>(times.back())});
  tinygltf::Animation anim;
  anim.name = options.clip_name;
  if (!options.contact.empty()) anim.extras = ContactExtras(options.contact);
  auto add_channel = [&](int node, const char* what, const std::vector<float>& values, int type) {
    AddLinearChannel(&anim, time_acc, bb.Accessor(bb.Add(values.data(), values.size() * 4, 0), kFloat, type, n), node,
                     what);
  };
  const size_t J = sk.joints.size();
  std::vector<std::vector<float>> rot(J, std::vector<float>(4 * n));
  std::vector<std::vector<float>> trans(J);
  trans[0].resize(3 * n);
  for (const auto& [j, offsets] : clip.joint_offset_m) trans[j].resize(3 * n);
  std::vector<Eigen::Isometry3d> world;
  std::vector<Eigen::Affine3d> nodes;
  std::vector<Eigen::Quaterniond> previous(J, Eigen::Quaterniond::Identity());
  for (size_t f = 0; f < n; ++f) {
    anim::WorldTransforms(sk, clip, f, &world);
    impl_->PoseNodes(world, &nodes);
    for (size_t j = 0; j < J; ++j) {
      const int node = impl_->joint_node[j], p = impl_->parent[node];
      const Eigen::Affine3d above = p >= 0 ? nodes[p] : Eigen::Affine3d::Identity();
      Eigen::Quaterniond q(RotationOf(above.linear().inverse() * nodes[node].linear()));
      q.normalize();
      if (f > 0 && q.coeffs().dot(previous[j].coeffs()) < 0) q.coeffs() *= -1.0;
      previous[j] = q;
      rot[j][4 * f + 0] = static_cast<float>(q.x());
      rot[j][4 * f + 1] = static_cast<float>(q.y());
      rot[j][4 * f + 2] = static_cast<float>(q.z());
      rot[j][4 * f + 3] = static_cast<float>(q.w());
      if (!trans[j].empty()) {
        const Eigen::Vector3d t = above.inverse() * nodes[node].translation();
        for (int i = 0; i < 3; ++i) trans[j][3 * f + i] = static_cast<float>(t[i]);
      }
    }
  }
  for (size_t j = 0; j < J; ++j) {
    const int node = impl_->joint_node[j];
    // An animated node has translation, rotation and scale, never a matrix (glTF 2.0, 3.7.2.1).
    tinygltf::Node& gn = m.nodes[node];
    if (gn.matrix.size() == 16) {
      const Eigen::Affine3d& a = impl_->local_rest[node];
      const Eigen::Matrix3d r = RotationOf(a.linear());
      const Eigen::Quaterniond q(r);
      const Eigen::Matrix3d s = r.transpose() * a.linear();
      gn.matrix.clear();
      gn.translation = {a.translation().x(), a.translation().y(), a.translation().z()};
      gn.rotation = {q.x(), q.y(), q.z(), q.w()};
      gn.scale = {s(0, 0), s(1, 1), s(2, 2)};
    }
    add_channel(node, "rotation", rot[j], TINYGLTF_TYPE_VEC4);
    if (!trans[j].empty()) add_channel(node, "translation", trans[j], TINYGLTF_TYPE_VEC3);
  }
  if (options.replace_clips) m.animations.clear();
  m.animations.erase(std::remove_if(m.animations.begin(), m.animations.end(),
                                    [&](const tinygltf::Animation& a) { return a.name == options.clip_name; }),
                     m.animations.end());
  m.animations.push_back(anim);
  const GltfRigContents want{m.meshes.size(), m.materials.size(),  m.textures.size(), m.images.size(),
                             m.skins.size(),  m.animations.size(), m.nodes.size()};
  return SerialiseGltf(&m, path, [&](const tinygltf::Model& back) {
    const GltfRigContents got{back.meshes.size(), back.materials.size(),  back.textures.size(), back.images.size(),
                              back.skins.size(),  back.animations.size(), back.nodes.size()};
    if (got.meshes != want.meshes || got.materials != want.materials || got.textures != want.textures ||
        got.images != want.images || got.skins != want.skins || got.animations != want.animations ||
        got.nodes != want.nodes || back.animations.back().channels.size() != anim.channels.size()) {
      return Internal(path + ": the written glTF does not read back with the rig's contents");
    }
    return Status::Ok();
  });
}

}  // namespace gaitlift::exporters
