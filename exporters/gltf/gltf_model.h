// The parts of the glTF exporters that hold tinygltf types (private to exporters/gltf):
// reading a file into a tinygltf::Model safely, appending data to its one
// buffer, and serialising it (parsed back before anything is handed out).
#pragma once

#include <tiny_gltf.h>

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "gaitlift/core/atomic_file.h"

namespace gaitlift::exporters {

// Reads a .glb or .gltf. URIs that leave the file's folder are refused
// before tinygltf opens them. tinygltf decodes the images (image.image holds
// pixels); their encoded bytes stay in their buffer views or files. No
// setter of tinygltf::TinyGLTF is called anywhere: with Debian's
// libtinygltf.so, SetImageLoader, even with a loader that does nothing,
// made the model's destructor free a wild pointer (the fuzz smoke, ASan,
// CesiumMan.glb); most likely the library and its header disagree on the
// class's layout.
Status LoadGltfModel(const std::string& path, tinygltf::Model* model);

// Reads accessor `index` of `components` values per element: floats, or
// unsigned bytes, shorts and ints (scaled to 0..1 when the accessor is
// normalised) when `integers` allows them. Errors name `what`: no sparse
// accessors, no reads past a view or buffer, finite values only.
StatusOr<std::vector<float>> ReadAccessor(const tinygltf::Model& m, int index, int components, const std::string& what,
                                          bool integers = false);

// Appends 4-byte aligned views to buffer 0 of a model, and accessors reading them.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* m);
  int Add(const void* data, size_t bytes, int target);
  int Accessor(int view, int component, int type, size_t count, std::vector<double> min = {},
               std::vector<double> max = {});

 private:
  tinygltf::Model* m_;
};

// Appends to `anim` a LINEAR sampler from accessor `input` (times) to
// `output` (values), and the channel that drives `node`'s `path` with it.
void AddLinearChannel(tinygltf::Animation* anim, int input, int output, int node, const std::string& path);

// The clip's extras: {"contact_l": [0|1 per frame], "contact_r": [...]} (feet planted).
tinygltf::Value ContactExtras(const std::vector<std::array<bool, 2>>& contact);

// Serialises `model` (all its data in buffer 0) for `path`: a .glb, or a
// .gltf with buffer 0 in NAME.bin beside it. The bytes are parsed back with
// tinygltf and handed to `check` before they are returned.
StatusOr<std::vector<PendingFile>> SerialiseGltf(tinygltf::Model* model, const std::string& path,
                                                 const std::function<Status(const tinygltf::Model&)>& check);

}  // namespace gaitlift::exporters
