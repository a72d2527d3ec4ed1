// libgaitlift_skeleton.so: io::LoadSkeleton, and assimp with it (see skeleton_plugin.h).
#include "skeleton_plugin.h"

extern "C" __attribute__((visibility("default"))) const gaitlift::cli::SkeletonApi* gaitlift_skeleton_api() {
  static const gaitlift::cli::SkeletonApi api = [] {
    gaitlift::cli::SkeletonApi a;
    a.load_skeleton = &gaitlift::io::LoadSkeleton;
    return a;
  }();
  return &api;
}
