// An artist's glTF rig kept whole, to add a walk to it (tinygltf inside).
//
// Load reads a .glb/.gltf rig. Its skin joints (every skin's, with the nodes
// between them and their common root) become an anim::Skeleton as
// io::LoadSkeleton gives one: parents first, node transforms above the
// joints and any scale baked in, offsets in world units (glTF: metres), rest
// rotations orthonormal; names made valid for the skeleton (the file keeps
// its own). Format writes the rig back with everything in it kept (scenes,
// nodes and their names, meshes, morph targets, materials, textures and
// images, skins, cameras, extras and extensions, its own animations) and
// one animation more: `clip` on those joints, a rotation channel per joint
// and translation channels on the root and on the joints the clip moves (IK
// targets). Buffers and image files are gathered into one buffer, so the
// output stands alone: a .glb, or a .gltf with NAME.bin beside it.
// LowestMeshPoint poses the rig's meshes (skinned, and rigid meshes hung on
// nodes) by clip frames and gives the height of their lowest vertex.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "gaitlift/anim/skeleton.h"
#include "gaitlift/core/atomic_file.h"

namespace gaitlift::exporters {

struct GltfRigExportOptions {
  std::string clip_name = "gaitlift";        // An animation of that name in the rig is replaced.
  bool replace_clips = false;                // Drop the rig's own animations.
  std::vector<std::array<bool, 2>> contact;  // Per frame, feet planted: the clip's extras when given.
};

// What a rig file holds (for the report, and for checking that it is all written back).
struct GltfRigContents {
  size_t meshes = 0, materials = 0, textures = 0, images = 0, skins = 0, animations = 0, nodes = 0;
};

class GltfRig {
 public:
  static StatusOr<GltfRig> Load(const std::string& path);
  GltfRig(GltfRig&&) noexcept;
  GltfRig& operator=(GltfRig&&) noexcept;
  ~GltfRig();

  const anim::Skeleton& skeleton() const;
  GltfRigContents contents() const;
  // Height (world +Y) of the lowest mesh vertex at each of `frames` of a
  // clip on skeleton(). Empty, with the reason in *why, when no mesh can be
  // read (compressed or quantised positions).
  std::vector<double> LowestMeshPoint(const anim::AnimationClip& clip, const std::vector<size_t>& frames,
                                      std::string* why) const;
  // The files to write for `path` (.glb: one; .gltf: the JSON and its .bin).
  StatusOr<std::vector<PendingFile>> Format(const anim::AnimationClip& clip, const std::string& path,
                                            const GltfRigExportOptions& options) const;

 private:
  struct Impl;
  explicit GltfRig(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gaitlift::exporters
