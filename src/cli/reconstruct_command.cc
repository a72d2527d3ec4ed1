// gaitlift reconstruct: tracks + camera -> 3D joints CSV.
#include "command_registry.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/io/tracks_csv.h"
#include "solve_options.h"

namespace gaitlift::cli {

Command AddReconstructCommand(CLI::App& app) {
  struct Args {
    SolveArgs solve;
    std::string output;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "reconstruct",
      "Recover 3D hip, knee, ankle (and toe/heel when tracked) of both legs from 2D tracks.\n"
      "Writes the joints CSV in the camera's world frame (+Y up, floor y = 0, metres) with per-frame\n"
      "quality (reproj_err_px, plane_id, filled).\n"
      "Example: gaitlift reconstruct tracks.csv --camera camera.yaml -o joints.csv --thigh 0.44 --shank 0.42");
  AddSolveOptions(sub, &args->solve);
  sub->add_option("-o,--output", args->output, "Joints CSV to write")->required();
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->output, {args->solve.tracks, args->solve.camera}, "-o"));
            if (!args->solve.camera_out.empty()) {
              GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(
                  args->solve.camera_out, {args->solve.tracks, args->solve.camera, args->output}, "--camera-out"));
            }
            reconstruct::ReconstructionReport report;
            GAITLIFT_ASSIGN_OR_RETURN(JointTrajectories3d joints, RunSolve(args->solve, out, err, &report));
            std::vector<PendingFile> files{{args->output, io::FormatJointsCsv(joints)}};
            AppendCameraOut(args->solve, &files);
            GAITLIFT_RETURN_IF_ERROR(WriteFilesAtomically(files));
            if (!args->solve.quiet) {
              for (const PendingFile& f : files) out << "wrote " << f.path << "\n";
            }
            return 0;
          }};
}

}  // namespace gaitlift::cli
