// gaitlift retarget (joints CSV -> BVH/glTF on the avatar or the user's rig).
#include "command_registry.h"
#include "export_options.h"
#include "gaitlift/io/tracks_csv.h"
#include "solve_options.h"  // CoreCount

namespace gaitlift::cli {

Command AddRetargetCommand(CLI::App& app) {
  struct Args {
    std::string joints;
    ExportArgs exports;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "retarget",
      "Joints CSV (e.g. from reconstruct) -> animation clips (BVH, glTF) on an avatar sized to the subject.\n"
      "Example: gaitlift retarget joints.csv -o walk.bvh -o walk.glb");
  sub->add_option("joints", args->joints, "Joints CSV (frame,time,LHip_x,LHip_y,LHip_z,...)")->required();
  AddExportOptions(sub, &args->exports);
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            GAITLIFT_RETURN_IF_ERROR(CheckExportPaths(args->exports, {args->joints}));
            std::vector<std::string> warnings;
            GAITLIFT_ASSIGN_OR_RETURN(JointTrajectories3d joints, io::ReadJointsCsv(args->joints, &warnings));
            for (const std::string& w : warnings) err << "warning: " << w << "\n";
            args->exports.threads = CoreCount();
            auto files = BuildExports(joints, args->exports, out, args->quiet);
            if (!files.ok()) return files.status().WithPrefix(args->joints);
            GAITLIFT_RETURN_IF_ERROR(WriteFilesAtomically(*files));
            if (!args->quiet) {
              for (const PendingFile& f : *files) out << "wrote " << f.path << "\n";
            }
            return 0;
          }};
}

}  // namespace gaitlift::cli
