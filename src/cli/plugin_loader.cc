// Finds and loads the CLI's plugins (vision_plugin.h, skeleton_plugin.h, ceres_plugin.h):
// beside the running binary (the build tree), then ../lib/gaitlift/ (an
// install under a prefix).
#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "ceres_plugin.h"
#include "skeleton_plugin.h"
#include "vision_plugin.h"

namespace gaitlift::cli {
namespace {

std::vector<std::filesystem::path> Candidates(const char* name) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {name};
  const std::filesystem::path dir = exe.parent_path();
  return {dir / name, dir.parent_path() / "lib" / "gaitlift" / name};
}

// The table a plugin's entry symbol returns, if it is this build's (its
// version field is `version`); else an error naming the places looked in
// and how to fix the installation.
template <typename Api>
StatusOr<const Api*> Load(const char* name, const char* symbol, const std::string& what) {
  std::string tried, why;
  for (const std::filesystem::path& p : Candidates(name)) {
    tried += (tried.empty() ? "" : ", ") + p.string();
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) continue;
    // Never closed: the table's functions stay in use until exit.
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* e = dlerror();
      why = e ? e : "dlopen failed";
      continue;
    }
    using Entry = const Api* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, symbol));
    const Api* api = entry ? entry() : nullptr;
    if (api == nullptr || api->version != Api::kVersion) {
      why = p.string() + " is from another gaitlift build";
      continue;
    }
    return api;
  }
  return Internal(what + " need " + std::string(name) + " (looked in " + tried + ")" + (why.empty() ? "" : ": " + why) +
                  "; it is built with the gaitlift binary - rebuild, or install both together");
}

decltype(&io::LoadSkeleton) g_skeleton_loader = nullptr;

}  // namespace

StatusOr<const VisionApi*> LoadVision() {
  static std::once_flag once;
  static StatusOr<const VisionApi*> loaded = Internal("not loaded");
  std::call_once(once, [] {
    loaded = Load<VisionApi>("libgaitlift_vision.so", kVisionApiSymbol, "the image and video commands");
  });
  return loaded;
}

void UseSkeletonLoader(decltype(&io::LoadSkeleton) load) { g_skeleton_loader = load; }

StatusOr<anim::Skeleton> LoadSkeletonFile(const std::string& path) {
  if (g_skeleton_loader != nullptr) return g_skeleton_loader(path);
  static std::once_flag once;
  static StatusOr<const SkeletonApi*> loaded = Internal("not loaded");
  std::call_once(once, [] {
    loaded = Load<SkeletonApi>("libgaitlift_skeleton.so", kSkeletonApiSymbol, "skeleton files (--skeleton FILE)");
  });
  GAITLIFT_ASSIGN_OR_RETURN(const SkeletonApi* api, loaded);
  return api->load_skeleton(path);
}

Status InstallReferenceMinimiser() {
  if (reconstruct::HasReferenceMinimiser()) return Status::Ok();
  static std::once_flag once;
  static StatusOr<const CeresApi*> loaded = Internal("not loaded");
  std::call_once(once, [] {
    loaded = Load<CeresApi>("libgaitlift_ceres.so", kCeresApiSymbol, "solves with --minimiser ceres");
    if (loaded.ok()) reconstruct::UseReferenceMinimiser((*loaded)->minimiser);
  });
  return loaded.status();
}

}  // namespace gaitlift::cli
