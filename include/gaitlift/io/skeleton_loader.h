// Loads an avatar's skeleton (joint hierarchy and rest pose) with assimp:
// glTF/GLB, FBX, Collada, BVH. With skinned meshes the joints are the bones
// and their ancestors up to their common root; without (BVH), every node.
// Node transforms above the joints, and any scale, are baked in: offsets
// come out in world units (metres for glTF) and rest rotations orthonormal.
#pragma once

#include <string>

#include "gaitlift/anim/skeleton.h"

namespace gaitlift::io {

StatusOr<anim::Skeleton> LoadSkeleton(const std::string& path);

}  // namespace gaitlift::io
