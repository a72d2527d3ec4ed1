#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "vision_plugin.h"

namespace gaitlift::cli {
namespace {

constexpr const char* kPluginName = "libgaitlift_vision.so";

// Where the plugin may be: beside the running binary (the build tree), then
// ../lib/gaitlift/ (an install under a prefix).
std::vector<std::filesystem::path> Candidates() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {kPluginName};
  const std::filesystem::path dir = exe.parent_path();
  return {dir / kPluginName, dir.parent_path() / "lib" / "gaitlift" / kPluginName};
}

StatusOr<const VisionApi*> Load() {
  std::string tried, why;
  for (const std::filesystem::path& p : Candidates()) {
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
    auto entry = reinterpret_cast<VisionApiEntry>(dlsym(handle, kVisionApiSymbol));
    const VisionApi* api = entry ? entry() : nullptr;
    if (api == nullptr || api->version != VisionApi::kVersion) {
      why = p.string() + " is from another gaitlift build";
      continue;
    }
    return api;
  }
  return Internal("the image and video commands need " + std::string(kPluginName) + " (looked in " + tried + ")" +
                  (why.empty() ? "" : ": " + why) +
                  "; it is built with the gaitlift binary - rebuild, or install both together");
}

}  // namespace

StatusOr<const VisionApi*> LoadVision() {
  static std::once_flag once;
  static StatusOr<const VisionApi*> loaded = Internal("not loaded");
  std::call_once(once, [] { loaded = Load(); });
  return loaded;
}

}  // namespace gaitlift::cli
