// gaitlift diff: keyframes of two clips against each other (golden files).
#include <ostream>

#include "command_registry.h"
#include "gaitlift/exporters/clip_diff.h"

namespace gaitlift::cli {

Command AddDiffCommand(CLI::App& app) {
  struct Args {
    std::string a, b;
    exporters::DiffOptions options;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "diff",
      "Compare the keyframes of two clips (BVH with BVH, glTF/GLB with glTF/GLB): hierarchy and names exactly,\n"
      "rotations as rotations (any Euler order; q == -q), positions, and world joint positions.\n"
      "Exit 0 equal within tolerance, 1 different (first offending frame, joint, channel; the largest\n"
      "deviation; how many keys differ), 2 bad input.\n"
      "Example: gaitlift diff golden/walk.v1.bvh out/walk.bvh --tol-rot 0.01");
  sub->add_option("a", args->a, "First clip (.bvh, .glb, .gltf)")->required();
  sub->add_option("b", args->b, "Second clip, same format")->required();
  sub->add_option("--tol-pos", args->options.tol_pos, "Position tolerance, file units (metres for glTF and gaitlift's BVH)")
      ->capture_default_str();
  sub->add_option("--tol-rot", args->options.tol_rot_deg, "Rotation tolerance, degrees")->capture_default_str();
  sub->add_flag("--json", args->json, "Print the result as JSON");
  return {sub, [args](std::ostream& out, std::ostream&) -> StatusOr<int> {
            GAITLIFT_ASSIGN_OR_RETURN(exporters::DiffResult r, exporters::DiffClips(args->a, args->b, args->options));
            out << (args->json ? r.Json(args->a, args->b) : r.Summary(args->a, args->b));
            return r.equal ? 0 : 1;
          }};
}

}  // namespace gaitlift::cli
