// gaitlift import: any tracker's output -> the canonical tracks CSV.
#include "command_registry.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/core/text.h"
#include "gaitlift/io/tracks_csv.h"
#include "solve_options.h"

namespace gaitlift::cli {

Command AddImportCommand(CLI::App& app) {
  struct Args {
    std::string input, output, camera, camera_name;
    std::string format = "auto", keypoints = "auto", joint_map;
    double fps = 30.0;
    bool quiet = false;
    bool keep_swaps = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "import",
      "Convert OpenPose JSON (BODY_25/BODY_25B), DeepLabCut CSV or MediaPipe landmarks into the canonical tracks CSV\n"
      "(what reconstruct and convert read directly too).\n"
      "Example: gaitlift import openpose_json/ -o tracks.csv --fps 60");
  sub->add_option("input", args->input, "Tracker output: file or folder")->required();
  sub->add_option("-o,--output", args->output, "Tracks CSV to write")->required();
  sub->add_option("--camera", args->camera, "Camera file: its image size turns MediaPipe's normalised coordinates into pixels");
  AddCameraNameOption(sub, &args->camera_name);
  AddImportOptions(sub, &args->format, &args->keypoints, &args->joint_map, &args->fps);
  AddKeepSwapsFlag(sub, &args->keep_swaps);
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->output, {args->input, args->camera}, "-o"));
            int w = 0, h = 0;
            if (!args->camera.empty()) {
              GAITLIFT_ASSIGN_OR_RETURN(camera::CameraModel cam, LoadCamera(args->camera, args->camera_name));
              w = cam.image_width_px;
              h = cam.image_height_px;
            }
            std::vector<std::string> warnings;
            std::string used;
            GAITLIFT_ASSIGN_OR_RETURN(Tracks2d t, LoadTracks(args->input, args->format, args->keypoints, args->joint_map,
                                                             args->fps, w, h, &warnings, &used));
            const std::string swaps = RepairSwaps(&t, args->keep_swaps);
            GAITLIFT_RETURN_IF_ERROR(WriteFileAtomically(args->output, io::FormatTracksCsv(t)));
            if (!args->quiet) {
              for (const std::string& wmsg : warnings) err << "warning: " << wmsg << "\n";
              if (!swaps.empty()) out << swaps << "\n";
              size_t seen = 0;
              for (const auto& row : t.points) {
                for (const auto& o : row) seen += o.valid() ? 1 : 0;
              }
              out << "import: " << args->input << " (" << used
                  << "): " << Count(static_cast<long long>(t.num_frames()), "frame") << ", " << seen
                  << " observed points -> " << args->output << "\n";
            }
            return 0;
          }};
}

}  // namespace gaitlift::cli
