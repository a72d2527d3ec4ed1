// gaitlift convert (tracks -> BVH/glTF): reconstruct and retarget in one run.
#include "command_registry.h"
#include "export_options.h"
#include "gaitlift/io/tracks_csv.h"
#include "solve_options.h"

namespace gaitlift::cli {

Command AddConvertCommand(CLI::App& app) {
  struct Args {
    SolveArgs solve;
    ExportArgs exports;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "convert",
      "Tracks + camera -> 3D legs -> animation clips (BVH, glTF) on an avatar sized to the subject.\n"
      "Example: gaitlift convert tracks.csv --camera camera.yaml -o walk.bvh -o walk.glb --joints-out joints.csv\n"
      "Open in Blender: File > Import > Motion Capture (.bvh) or glTF 2.0 (.glb), or scripts/blender-import.");
  AddSolveOptions(sub, &args->solve);
  AddExportOptions(sub, &args->exports);
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            GAITLIFT_RETURN_IF_ERROR(CheckExportPaths(args->exports, {args->solve.tracks, args->solve.camera}));
            if (!args->solve.camera_out.empty()) {
              std::vector<std::string> taken = args->exports.outputs;
              taken.push_back(args->solve.tracks);
              taken.push_back(args->solve.camera);
              if (!args->exports.joints_out.empty()) taken.push_back(args->exports.joints_out);
              GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->solve.camera_out, taken, "--camera-out"));
            }
            reconstruct::ReconstructionReport report;
            GAITLIFT_ASSIGN_OR_RETURN(JointTrajectories3d joints, RunSolve(args->solve, out, err, &report));
            args->exports.threads = args->solve.options.num_threads;
            GAITLIFT_ASSIGN_OR_RETURN(std::vector<PendingFile> files,
                                      BuildExports(joints, args->exports, out, args->solve.quiet));
            AppendCameraOut(args->solve, &files);
            GAITLIFT_RETURN_IF_ERROR(WriteFilesAtomically(files));
            if (!args->solve.quiet) {
              for (const PendingFile& f : files) out << "wrote " << f.path << "\n";
            }
            return 0;
          }};
}

}  // namespace gaitlift::cli
