// Skeleton files (glTF/GLB, FBX, Collada, BVH rigs: io::LoadSkeleton) are
// read with assimp, loaded only when a command is given one.
//
// assimp and its libraries (Draco, minizip) cost every command ~2 ms of
// process start, a few per cent of a short clip's whole reconstruct. They
// live in libgaitlift_skeleton.so beside the binary (or in ../lib/gaitlift/
// after an install), found as the vision plugin is (vision_plugin.h).
#pragma once

#include <string>

#include "gaitlift/anim/skeleton.h"
#include "gaitlift/core/status.h"
#include "gaitlift/io/skeleton_loader.h"

namespace gaitlift::cli {

struct SkeletonApi {
  // Bumped whenever the table or a type it passes changes.
  static constexpr int kVersion = 1;
  int version = kVersion;
  decltype(&io::LoadSkeleton) load_skeleton = nullptr;
};

inline constexpr const char* kSkeletonApiSymbol = "gaitlift_skeleton_api";

// io::LoadSkeleton through the plugin, loaded once; or through `load`, for
// a program that links the loader itself (the Python module does).
StatusOr<anim::Skeleton> LoadSkeletonFile(const std::string& path);
void UseSkeletonLoader(decltype(&io::LoadSkeleton) load);

}  // namespace gaitlift::cli
