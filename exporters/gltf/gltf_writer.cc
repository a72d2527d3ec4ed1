#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gaitlift/core/text.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gltf_model.h"

namespace gaitlift::exporters {
namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

struct Mesh {
  std::vector<float> positions, normals, weights;
  std::vector<uint16_t> joints;
  std::vector<uint16_t> indices;
};

// A box from a to b (world, rest pose) of half width w, raised by `lift`
// along +Y, bound to joint j.
void AddBox(Eigen::Vector3d a, Eigen::Vector3d b, double w, int joint, Mesh* mesh, double lift = 0.0) {
  a.y() += lift;
  b.y() += lift;
  Eigen::Vector3d axis = b - a;
  const double len = axis.norm();
  if (len < 1e-6) return;
  axis /= len;
  Eigen::Vector3d u = std::abs(axis.y()) < 0.9 ? axis.cross(Eigen::Vector3d::UnitY()) : axis.cross(Eigen::Vector3d::UnitX());
  u.normalize();
  const Eigen::Vector3d v = axis.cross(u);
  // Six faces: normal, and the two in-face axes.
  const Eigen::Vector3d centre = 0.5 * (a + b);
  const Eigen::Vector3d half[3] = {u * w, v * w, axis * (0.5 * len)};
  for (int f = 0; f < 6; ++f) {
    const int k = f / 2;
    const double s = (f % 2) ? -1.0 : 1.0;
    const Eigen::Vector3d n = half[k].normalized() * s;
    const Eigen::Vector3d e1 = half[(k + 1) % 3], e2 = half[(k + 2) % 3] * s;
    const uint16_t base = static_cast<uint16_t>(mesh->positions.size() / 3);
    const Eigen::Vector3d c = centre + half[k] * s;
    const Eigen::Vector3d corners[4] = {c - e1 - e2, c + e1 - e2, c + e1 + e2, c - e1 + e2};
    for (const Eigen::Vector3d& p : corners) {
      for (int i = 0; i < 3; ++i) {
        mesh->positions.push_back(static_cast<float>(p[i]));
        mesh->normals.push_back(static_cast<float>(n[i]));
      }
      mesh->joints.insert(mesh->joints.end(), {static_cast<uint16_t>(joint), 0, 0, 0});
      mesh->weights.insert(mesh->weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
    for (int i : {0, 1, 2, 0, 2, 3}) mesh->indices.push_back(static_cast<uint16_t>(base + i));
  }
}

}  // namespace

StatusOr<std::vector<PendingFile>> FormatGltf(const anim::Skeleton& sk, const anim::AnimationClip& clip,
                                              const std::string& path, const GltfExportOptions& options) {
  GAITLIFT_RETURN_IF_ERROR(sk.Validate());
  GAITLIFT_RETURN_IF_ERROR(clip.Validate(sk));
  const std::string lower = ToLower(path);
  const bool binary = EndsWith(lower, ".glb");
  if (!binary && !EndsWith(lower, ".gltf")) return InvalidArgument(path + ": expected a .glb or .gltf file name");
  const size_t J = sk.joints.size();
  if (J > 65535) return InvalidArgument("skeleton: too many joints for glTF joint indices");

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "gaitlift";
  BufferBuilder bb(&m);

  // Joint nodes with rest translations and rotations; the rest pose binds the skin.
  std::vector<Eigen::Isometry3d> rest;
  anim::RestWorldTransforms(sk, &rest);
  std::vector<Eigen::Vector3d> rest_world(J);
  for (size_t j = 0; j < J; ++j) {
    tinygltf::Node node;
    node.name = sk.joints[j].name;
    const Eigen::Vector3d t = sk.joints[j].rest_offset_m + (j == 0 ? clip.root_translation_m[0] : Eigen::Vector3d::Zero());
    node.translation = {t.x(), t.y(), t.z()};
    const Eigen::Quaterniond& q = sk.joints[j].rest_rotation;
    if (!q.isApprox(Eigen::Quaterniond::Identity(), 1e-12)) {
      const Eigen::Quaterniond u = q.normalized();
      node.rotation = {u.x(), u.y(), u.z(), u.w()};
    }
    rest_world[j] = rest[j].translation();
    m.nodes.push_back(node);
  }
  for (size_t j = 1; j < J; ++j) m.nodes[sk.joints[j].parent].children.push_back(static_cast<int>(j));
  // Leaf tips as plain child nodes (not joints, not animated): the bone's end for viewers and for read-back.
  for (size_t j = 0; j < J; ++j) {
    if (!sk.IsLeaf(static_cast<int>(j))) continue;
    tinygltf::Node tip;
    tip.name = sk.joints[j].name + "_end";
    const Eigen::Vector3d& e = sk.joints[j].end_offset_m;
    tip.translation = {e.x(), e.y(), e.z()};
    m.nodes.push_back(tip);
    m.nodes[j].children.push_back(static_cast<int>(m.nodes.size()) - 1);
  }

  // Skin: inverse bind matrices of the rest pose, computed in double,
  // column-major, the fourth row written exactly 0 0 0 1.
  std::vector<float> ibm(16 * J, 0.0f);
  for (size_t j = 0; j < J; ++j) {
    const Eigen::Matrix4d inv = rest[j].inverse().matrix();
    float* M = &ibm[16 * j];
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 3; ++r) M[4 * c + r] = static_cast<float>(inv(r, c));
      M[4 * c + 3] = c == 3 ? 1.0f : 0.0f;
    }
  }
  tinygltf::Skin skin;
  skin.name = "avatar";
  for (size_t j = 0; j < J; ++j) skin.joints.push_back(static_cast<int>(j));
  skin.skeleton = 0;
  skin.inverseBindMatrices =
      bb.Accessor(bb.Add(ibm.data(), ibm.size() * 4, 0), kFloat, TINYGLTF_TYPE_MAT4, J);
  m.skins.push_back(skin);

  std::vector<int> scene_nodes = {0};
  if (options.mannequin) {
    Mesh mesh;
    // No boxes on the bones a clip moves on their own (a rig's IK targets and pole bones, and what hangs below
    // them): they are handles, not limbs.
    std::vector<bool> handle(J, false);
    for (size_t j = 1; j < J; ++j)
      handle[j] = clip.joint_offset_m.count(static_cast<int>(j)) || handle[sk.joints[j].parent];
    for (size_t j = 1; j < J; ++j) {
      if (handle[j]) continue;
      const int p = sk.joints[j].parent;
      const double len = sk.joints[j].rest_offset_m.norm();
      AddBox(rest_world[p], rest_world[j], std::clamp(0.18 * len, 0.02, 0.08), p, &mesh);
    }
    for (size_t j = 0; j < J; ++j) {
      if (!sk.IsLeaf(static_cast<int>(j)) || handle[j]) continue;
      const Eigen::Vector3d& end = sk.joints[j].end_offset_m;
      const double w = std::clamp(0.3 * end.norm(), 0.02, 0.09);
      // A tip that points down (a toe reaching the floor) sits on it: its box is raised by its half width.
      const Eigen::Vector3d tip = rest[j] * end;
      AddBox(rest_world[j], tip, w, static_cast<int>(j), &mesh, (tip - rest_world[j]).y() < 0 ? w : 0.0);
    }
    std::vector<double> mn(3, INFINITY), mx(3, -INFINITY);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      mn[i % 3] = std::min(mn[i % 3], static_cast<double>(mesh.positions[i]));
      mx[i % 3] = std::max(mx[i % 3], static_cast<double>(mesh.positions[i]));
    }
    const size_t nv = mesh.positions.size() / 3;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = bb.Accessor(bb.Add(mesh.positions.data(), mesh.positions.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                              kFloat, TINYGLTF_TYPE_VEC3, nv, mn, mx);
    prim.attributes["NORMAL"] = bb.Accessor(bb.Add(mesh.normals.data(), mesh.normals.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                            kFloat, TINYGLTF_TYPE_VEC3, nv);
    prim.attributes["JOINTS_0"] =
        bb.Accessor(bb.Add(mesh.joints.data(), mesh.joints.size() * 2, TINYGLTF_TARGET_ARRAY_BUFFER),
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, nv);
    prim.attributes["WEIGHTS_0"] = bb.Accessor(bb.Add(mesh.weights.data(), mesh.weights.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                               kFloat, TINYGLTF_TYPE_VEC4, nv);
    prim.indices = bb.Accessor(bb.Add(mesh.indices.data(), mesh.indices.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, mesh.indices.size());
    tinygltf::Material mat;
    mat.name = "mannequin";
    mat.pbrMetallicRoughness.baseColorFactor = {0.55, 0.62, 0.75, 1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 0.8;
    m.materials.push_back(mat);
    prim.material = 0;
    tinygltf::Mesh gm;
    gm.name = "mannequin";
    gm.primitives.push_back(prim);
    m.meshes.push_back(gm);
    tinygltf::Node mesh_node;
    mesh_node.name = "mannequin";
    mesh_node.mesh = 0;
    mesh_node.skin = 0;
    m.nodes.push_back(mesh_node);
    scene_nodes.push_back(static_cast<int>(m.nodes.size()) - 1);
  }

  // Animation.
  const size_t n = clip.num_frames();
  std::vector<float> times(n);
  for (size_t f = 0; f < n; ++f) {
    times[f] = static_cast<float>(static_cast<double>(f) * clip.frame_time_s);
    if (f > 0 && !(times[f] > times[f - 1])) {
      return InvalidArgument("clip: frame times are not strictly increasing in float32 (frame time too small)");
    }
  }
  const int time_acc = bb.Accessor(bb.Add(times.data(), times.size() * 4, 0), kFloat, TINYGLTF_TYPE_SCALAR, n,
                                   {static_cast<double>(times.front())}, {static_cast<double>(times.back())});
  tinygltf::Animation anim;
  anim.name = options.clip_name;
  if (!options.contact.empty()) anim.extras = ContactExtras(options.contact);
  auto add_channel = [&](int node, const char* path_name, int output) {
    AddLinearChannel(&anim, time_acc, output, node, path_name);
  };
  std::vector<float> trans(3 * n);
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Vector3d t = clip.root_translation_m[f] + sk.joints[0].rest_offset_m;
    for (int i = 0; i < 3; ++i) trans[3 * f + i] = static_cast<float>(t[i]);
  }
  add_channel(0, "translation", bb.Accessor(bb.Add(trans.data(), trans.size() * 4, 0), kFloat, TINYGLTF_TYPE_VEC3, n));
  for (const auto& [j, offsets] : clip.joint_offset_m) {  // A rig's IK targets.
    for (size_t f = 0; f < n; ++f) {
      for (int i = 0; i < 3; ++i) trans[3 * f + i] = static_cast<float>(offsets[f][i]);
    }
    add_channel(j, "translation",
                bb.Accessor(bb.Add(trans.data(), trans.size() * 4, 0), kFloat, TINYGLTF_TYPE_VEC3, n));
  }
  for (size_t j = 0; j < J; ++j) {
    std::vector<float> q(4 * n);
    for (size_t f = 0; f < n; ++f) {
      const Eigen::Quaterniond& r = clip.local_rotation[f][j];
      const double norm = r.norm();
      q[4 * f + 0] = static_cast<float>(r.x() / norm);
      q[4 * f + 1] = static_cast<float>(r.y() / norm);
      q[4 * f + 2] = static_cast<float>(r.z() / norm);
      q[4 * f + 3] = static_cast<float>(r.w() / norm);
    }
    add_channel(static_cast<int>(j), "rotation", bb.Accessor(bb.Add(q.data(), q.size() * 4, 0), kFloat, TINYGLTF_TYPE_VEC4, n));
  }
  m.animations.push_back(anim);
  m.buffers[0].name = "data";
  tinygltf::Scene scene;
  scene.name = "gaitlift";
  scene.nodes = scene_nodes;
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  // Serialise, and parse back before anything is written.
  const size_t channels = anim.channels.size(), nodes = m.nodes.size();
  return SerialiseGltf(&m, path, [&](const tinygltf::Model& back) {
    if (back.nodes.size() != nodes || back.animations.size() != 1 || back.animations[0].channels.size() != channels) {
      return Internal(path + ": the written glTF does not read back as written");
    }
    return Status::Ok();
  });
}

}  // namespace gaitlift::exporters
