#include "gltf_model.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gaitlift/core/text.h"

namespace gaitlift::exporters {

Status LoadGltfModel(const std::string& path, tinygltf::Model* m) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string bytes, ReadFileToString(path, 512u << 20));
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  tinygltf::TinyGLTF io;
  std::string err, warn;
  std::string base = std::filesystem::path(path).parent_path().string();
  if (base.empty()) base = ".";
  bool ok = false;
  if (binary) {
    ok = io.LoadBinaryFromMemory(m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                 static_cast<unsigned>(bytes.size()), base);
  } else {
    // Refuse URIs that leave the file's folder before tinygltf opens them.
    nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
    if (j.is_discarded()) return InvalidArgument(path + ": not valid JSON (expected glTF 2.0)");
    for (const char* key : {"buffers", "images"}) {
      if (!j.contains(key) || !j[key].is_array()) continue;
      for (const auto& b : j[key]) {
        if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string()) continue;
        const std::string uri = b["uri"];
        if (uri.rfind("data:", 0) == 0) continue;
        if (uri.find("..") != std::string::npos || (!uri.empty() && uri[0] == '/') ||
            uri.find(':') != std::string::npos) {
          return InvalidArgument(path + ": " + key + " uri '" + uri + "' leaves the file's folder; refused");
        }
      }
    }
    ok = io.LoadASCIIFromString(m, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), base);
  }
  if (!ok) return InvalidArgument(path + ": not a readable glTF 2.0 file: " + Trim(err).data());
  return Status::Ok();
}

StatusOr<std::vector<float>> ReadAccessor(const tinygltf::Model& m, int index, int components, const std::string& what,
                                          bool integers) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size()))
    return InvalidArgument(what + ": accessor out of range");
  const tinygltf::Accessor& a = m.accessors[index];
  const int type = a.componentType;
  const bool is_int = type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                      type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  if (type != TINYGLTF_COMPONENT_TYPE_FLOAT && !(integers && is_int)) {
    return InvalidArgument(what +
                           (integers ? ": expected float or unsigned integer values" : ": expected float values"));
  }
  if (a.sparse.isSparse) return InvalidArgument(what + ": sparse accessors are not read");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size())) {
    return InvalidArgument(what + ": accessor has no buffer view");
  }
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size())) return InvalidArgument(what + ": bad buffer");
  const auto& data = m.buffers[v.buffer].data;
  const size_t size = static_cast<size_t>(tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(type)));
  const size_t element = size * static_cast<size_t>(components);
  const size_t stride = v.byteStride ? v.byteStride : element;
  const size_t start = v.byteOffset + a.byteOffset;
  if (a.count > 0 && (start + stride * (a.count - 1) + element > data.size() ||
                      start + stride * (a.count - 1) + element > v.byteOffset + v.byteLength)) {
    return InvalidArgument(what + ": accessor reads past the end of its buffer");
  }
  std::vector<float> out(a.count * static_cast<size_t>(components));
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* e = &data[start + i * stride];
    for (int c = 0; c < components; ++c) {
      float value = 0;
      if (type == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        std::memcpy(&value, e + 4 * c, 4);
      } else if (size == 1) {
        value = e[c] / (a.normalized ? 255.0f : 1.0f);
      } else if (size == 2) {
        uint16_t u;
        std::memcpy(&u, e + 2 * c, 2);
        value = u / (a.normalized ? 65535.0f : 1.0f);
      } else {
        uint32_t u;
        std::memcpy(&u, e + 4 * c, 4);
        value = static_cast<float>(u);
      }
      if (!std::isfinite(value)) return InvalidArgument(what + ": value is not finite");
      out[i * static_cast<size_t>(components) + static_cast<size_t>(c)] = value;
    }
  }
  return out;
}

BufferBuilder::BufferBuilder(tinygltf::Model* m) : m_(m) {
  if (m_->buffers.empty()) m_->buffers.emplace_back();
}

int BufferBuilder::Add(const void* data, size_t bytes, int target) {
  auto& buf = m_->buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  if (target) view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  m_->bufferViews.push_back(view);
  return static_cast<int>(m_->bufferViews.size()) - 1;
}

int BufferBuilder::Accessor(int view, int component, int type, size_t count, std::vector<double> min,
                            std::vector<double> max) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m_->accessors.push_back(a);
  return static_cast<int>(m_->accessors.size()) - 1;
}

void AddLinearChannel(tinygltf::Animation* anim, int input, int output, int node, const std::string& path) {
  tinygltf::AnimationSampler s;
  s.input = input;
  s.output = output;
  s.interpolation = "LINEAR";
  anim->samplers.push_back(s);
  tinygltf::AnimationChannel c;
  c.sampler = static_cast<int>(anim->samplers.size()) - 1;
  c.target_node = node;
  c.target_path = path;
  anim->channels.push_back(c);
}

tinygltf::Value ContactExtras(const std::vector<std::array<bool, 2>>& contact) {
  tinygltf::Value::Object o;
  for (int s = 0; s < 2; ++s) {
    tinygltf::Value::Array a;
    a.reserve(contact.size());
    for (const auto& c : contact) a.emplace_back(c[s] ? 1 : 0);
    o[s == 0 ? "contact_l" : "contact_r"] = tinygltf::Value(std::move(a));
  }
  return tinygltf::Value(std::move(o));
}

StatusOr<std::vector<PendingFile>> SerialiseGltf(tinygltf::Model* m, const std::string& path,
                                                 const std::function<Status(const tinygltf::Model&)>& check) {
  const bool binary = EndsWith(ToLower(path), ".glb");
  if (m->buffers.size() != 1) return Internal(path + ": expected all data in one buffer");
  m->buffers[0].uri.clear();
  tinygltf::TinyGLTF io;
  std::ostringstream os;
  if (!io.WriteGltfSceneToStream(m, os, !binary, binary)) return Internal(path + ": tinygltf could not serialise");
  std::string bytes = os.str();
  tinygltf::Model back;
  std::string err, warn;
  const bool ok =
      binary ? io.LoadBinaryFromMemory(&back, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                       static_cast<unsigned>(bytes.size()))
             : io.LoadASCIIFromString(&back, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), "");
  if (!ok) return Internal(path + ": the written glTF does not read back (" + err + ")");
  GAITLIFT_RETURN_IF_ERROR(check(back));
  if (binary) return std::vector<PendingFile>{{path, bytes}};
  // .gltf: move the embedded buffer into NAME.bin beside it.
  const std::filesystem::path p(path);
  const std::string bin_name = p.stem().string() + ".bin";
  nlohmann::json j = nlohmann::json::parse(bytes);
  j["buffers"][0]["uri"] = bin_name;
  const std::string bin(reinterpret_cast<const char*>(m->buffers[0].data.data()), m->buffers[0].data.size());
  return std::vector<PendingFile>{{path, j.dump(2) + "\n"}, {(p.parent_path() / bin_name).string(), bin}};
}

}  // namespace gaitlift::exporters
