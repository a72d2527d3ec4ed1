// Export options shared by `convert` and `retarget`: joints -> avatar clip -> files.
#pragma once

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "gaitlift/core/atomic_file.h"
#include "gaitlift/core/types.h"

namespace gaitlift::cli {

struct ExportArgs {
  std::vector<std::string> outputs;  // .bvh, .glb, .gltf
  std::string joints_out;
  std::string skeleton = "mixamo";  // A preset, or a rig file (.glb, .gltf, .bvh, .fbx, .dae).
  std::string skeleton_map;
  std::string bvh_units = "m";
  std::string bvh_order = "ZXY";
  bool arm_swing = false;
  bool no_mesh = false;
  std::string clip_name;       // Empty: "gaitlift" on a rig file, "walk" on the own avatar.
  bool replace_clips = false;  // glTF rig: drop the rig's own animations.
  int threads = 1;  // For formatting (convert passes the solver's --threads).
};

void AddExportOptions(CLI::App* sub, ExportArgs* args);
// Checks output paths before any work (refuses inputs, folders, unknown extensions).
Status CheckExportPaths(const ExportArgs& args, const std::vector<std::string>& inputs);
// Retargets and formats every output; nothing is written here.
StatusOr<std::vector<PendingFile>> BuildExports(const JointTrajectories3d& joints, const ExportArgs& args,
                                                std::ostream& out, bool quiet);

}  // namespace gaitlift::cli
