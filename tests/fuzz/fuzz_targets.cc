// libFuzzer targets for every parser (built with -DGAITLIFT_BUILD_FUZZERS=ON
// and clang; one binary per target, selected by GAITLIFT_FUZZ_TARGET).
// Each must return normally on any input: errors are Status values.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/exporters/gltf_exporter.h"
#include "gaitlift/io/bvh_document.h"
#include "gaitlift/io/track_importers.h"
#include "gaitlift/io/tracks_csv.h"

namespace {

// Some readers take paths: the input goes into a private temporary file.
[[maybe_unused]] std::string TempFile(const uint8_t* data, size_t size, const char* suffix) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/gaitlift_fuzz_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  const std::string path = dir + "/input" + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

[[maybe_unused]] void Check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 20)) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  using namespace gaitlift;
#if defined(GAITLIFT_FUZZ_TRACKS_CSV)
  std::vector<std::string> w;
  auto t = io::ParseTracksCsv(text, "fuzz.csv", &w);
  if (t.ok()) {
    // Round trip: what we write reads back to the same tracks.
    auto back = io::ParseTracksCsv(io::FormatTracksCsv(*t), "back.csv", nullptr);
    Check(back.ok());
    Check(back->num_frames() == t->num_frames());
    Check(io::FormatTracksCsv(*back) == io::FormatTracksCsv(*t));
  }
#elif defined(GAITLIFT_FUZZ_JOINTS_CSV)
  auto j = io::ParseJointsCsv(text, "fuzz.csv", nullptr);
  if (j.ok()) {
    auto back = io::ParseJointsCsv(io::FormatJointsCsv(*j), "back.csv", nullptr);
    Check(back.ok());
    Check(io::FormatJointsCsv(*back) == io::FormatJointsCsv(*j));
  }
#elif defined(GAITLIFT_FUZZ_BVH)
  auto d = io::bvh::ParseBvh(text, "fuzz.bvh");
  if (d.ok()) {
    std::vector<Eigen::Isometry3d> world;
    io::bvh::GlobalTransforms(*d, d->num_frames - 1, io::bvh::PositionReading::kAddToOffset, &world);
  }
#elif defined(GAITLIFT_FUZZ_CAMERA)
  auto a = camera::ParseCamera(text, "fuzz.yaml", false);
  auto b = camera::ParseCamera(text, "fuzz.json", true);
  if (a.ok()) {
    auto yaml = camera::FormatCameraYaml(*a, "");
    Check(yaml.ok());
    Check(camera::ParseCamera(*yaml, "back.yaml", false).ok());
  }
  (void)b;
#elif defined(GAITLIFT_FUZZ_OPENPOSE)
  io::TrackImportOptions o;
  o.format = io::TrackFormat::kOpenPose;
  (void)io::ReadTracks(TempFile(data, size, ".json"), o, nullptr);
#elif defined(GAITLIFT_FUZZ_DEEPLABCUT)
  io::TrackImportOptions o;
  o.format = io::TrackFormat::kDeepLabCut;
  (void)io::ReadTracks(TempFile(data, size, ".csv"), o, nullptr);
#elif defined(GAITLIFT_FUZZ_GLTF)
  (void)exporters::ReadGltfClip(TempFile(data, size, size >= 4 && text.compare(0, 4, "glTF") == 0 ? ".glb" : ".gltf"));
#else
#error "define one GAITLIFT_FUZZ_* target"
#endif
  return 0;
}
