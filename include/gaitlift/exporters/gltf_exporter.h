// glTF 2.0 writer (tinygltf) following docs/formats.md: Y-up, metres,
// the figure facing +Z; one node per joint with its rest translation; a skin
// with float inverse bind matrices (fourth row exactly 0 0 0 1) and a simple
// skinned mannequin (a box per bone, each vertex bound to one joint) so the
// avatar shows in any viewer; one animation with a rotation channel per
// joint and a translation channel on the root, LINEAR samplers, float32 times
// from 0 strictly increasing, unit quaternions (xyzw) in one hemisphere.
// One buffer: embedded in a .glb, or beside a .gltf as NAME.bin. The bytes
// are parsed back with tinygltf before they are handed out.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gaitlift/anim/skeleton.h"
#include "gaitlift/core/atomic_file.h"

namespace gaitlift::exporters {

struct GltfExportOptions {
  bool mannequin = true;       // Add the skinned mesh.
  std::string clip_name = "walk";
  std::vector<std::array<bool, 2>> contact;  // Per frame, feet planted: the clip's extras when given.
};

// The files to write for `path` (.glb: one; .gltf: the JSON and its .bin).
StatusOr<std::vector<PendingFile>> FormatGltf(const anim::Skeleton& skeleton, const anim::AnimationClip& clip,
                                              const std::string& path, const GltfExportOptions& options);

// Reads a glTF/GLB written by FormatGltf (or any with a skin and one
// animation of TRS channels) back into a skeleton and clip: joints in skin
// order (parents first), rest offsets from the node translations, keys
// sampled per input time. Errors name the file and what was expected.
struct GltfClip {
  anim::Skeleton skeleton;
  anim::AnimationClip clip;
  std::vector<float> times_s;
};
StatusOr<GltfClip> ReadGltfClip(const std::string& path);

}  // namespace gaitlift::exporters
