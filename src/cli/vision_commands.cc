// Commands that read or write camera images: calibrate, render-board, track,
// preview. Their OpenCV code is in the vision plugin (vision_plugin.h),
// loaded when one of them runs.
#include <filesystem>
#include <iostream>
#include <ostream>

#include "command_registry.h"
#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/core/text.h"
#include "gaitlift/io/tracks_csv.h"
#include "progress.h"
#include "solve_options.h"
#include "vision_plugin.h"

namespace gaitlift::cli {
namespace {

struct BoardArgs {
  std::string size = "9x6";
  double square_m = 0.025, marker_m = 0;
  std::string dictionary = "DICT_4X4_50";
  bool charuco = false;
};

void AddBoardOptions(CLI::App* sub, BoardArgs* b) {
  sub->add_option("--board", b->size, "Chessboard inner corners COLSxROWS (ChArUco: squares)")->capture_default_str();
  sub->add_option("--square", b->square_m, "Square size, metres")->capture_default_str();
  sub->add_flag("--charuco", b->charuco, "A ChArUco board (needs --marker)");
  sub->add_option("--marker", b->marker_m, "ChArUco marker size, metres");
  sub->add_option("--dictionary", b->dictionary, "ChArUco ArUco dictionary")->capture_default_str();
}

StatusOr<vision::BoardSpec> Board(const VisionApi& v, const BoardArgs& b) {
  vision::BoardSpec spec;
  spec.kind = b.charuco ? vision::BoardSpec::Kind::kCharuco : vision::BoardSpec::Kind::kChessboard;
  spec.square_m = b.square_m;
  spec.marker_m = b.marker_m;
  spec.dictionary = b.dictionary;
  GAITLIFT_ASSIGN_OR_RETURN(spec, v.parse_board_size(b.size, spec));
  GAITLIFT_RETURN_IF_ERROR(v.validate_board(spec));
  return spec;
}

}  // namespace

Command AddCalibrateCommand(CLI::App& app) {
  struct Args {
    std::vector<std::string> inputs;
    std::string output, floor;
    BoardArgs board;
    int distortion = 5, max_views = 60;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Camera intrinsics and distortion from views of a chessboard or ChArUco board (OpenCV), written as OpenCV YAML\n"
      "(what --camera reads). With --floor, also the extrinsics from a view of the board lying on the floor: the\n"
      "world is then Y-up with the floor at y = 0, its origin at the board's first corner.\n"
      "Examples:\n"
      "  gaitlift calibrate views/*.png --board 9x6 --square 0.025 -o camera.yaml\n"
      "  gaitlift calibrate board.mp4 --board 9x6 --square 0.025 --floor floor.png -o camera.yaml\n"
      "  gaitlift calibrate views/*.png --charuco --board 8x6 --square 0.035 --marker 0.026 -o camera.yaml");
  sub->add_option("inputs", args->inputs, "Board images (PNG, JPEG, ...) or videos")->required();
  sub->add_option("-o,--output", args->output, "Camera YAML to write")->required();
  AddBoardOptions(sub, &args->board);
  sub->add_option("--floor", args->floor, "A view of the board lying flat on the floor (sets the extrinsics)");
  sub->add_option("--distortion", args->distortion, "Distortion coefficients: 4, 5 or 8 (rational)")->capture_default_str();
  sub->add_option("--max-views", args->max_views, "A video is sampled down to this many frames")->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            std::vector<std::string> ins = args->inputs;
            if (!args->floor.empty()) ins.push_back(args->floor);
            GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->output, ins, "-o"));
            GAITLIFT_ASSIGN_OR_RETURN(const VisionApi* v, LoadVision());
            vision::CalibrationOptions o;
            GAITLIFT_ASSIGN_OR_RETURN(o.board, Board(*v, args->board));
            o.distortion_terms = args->distortion;
            o.max_video_frames = args->max_views;
            o.floor_view = args->floor;
            Progress progress{args->quiet, "calibrate: reading views"};
            GAITLIFT_ASSIGN_OR_RETURN(vision::CalibrationResult r,
                                      v->calibrate_camera(args->inputs, o, [&](int d, int t) {
                                        progress(static_cast<size_t>(d), static_cast<size_t>(t));
                                      }));
            GAITLIFT_ASSIGN_OR_RETURN(
                std::string yaml,
                camera::FormatCameraYaml(r.camera, "gaitlift calibrate: " + std::to_string(r.views_used) +
                                                       " views, RMS reprojection " + FormatFixed(r.rms_px, 3) + " px"));
            GAITLIFT_RETURN_IF_ERROR(WriteFileAtomically(args->output, yaml));
            if (args->quiet) return 0;
            for (const std::string& w : r.warnings) err << "warning: " << w << "\n";
            for (const std::string& u : r.unused) err << "warning: " << u << ": no board found; view not used\n";
            const camera::CameraModel& c = r.camera;
            out << "calibrate: " << r.views_used << " views, RMS reprojection " << FormatFixed(r.rms_px, 3)
                << " px, coverage " << FormatFixed(100 * r.coverage, 0) << " % of the image\n"
                << "  fx " << FormatFixed(c.fx_px, 2) << " fy " << FormatFixed(c.fy_px, 2) << " cx " << FormatFixed(c.cx_px, 2)
                << " cy " << FormatFixed(c.cy_px, 2) << " px; distortion";
            for (double d : c.distortion) out << " " << FormatDouble(d);
            out << "\n";
            if (c.has_extrinsics) {
              const Eigen::Vector3d centre = c.CentreInWorld();
              out << "  floor view: RMS " << FormatFixed(r.floor_rms_px, 3) << " px; camera centre (" << FormatFixed(centre.x(), 3)
                  << ", " << FormatFixed(centre.y(), 3) << ", " << FormatFixed(centre.z(), 3) << ") m, "
                  << FormatFixed(centre.y(), 3) << " m above the floor\n";
            }
            out << "wrote " << args->output << "\n";
            return 0;
          }};
}

Command AddRenderBoardCommand(CLI::App& app) {
  struct Args {
    std::string camera, camera_name, output;
    BoardArgs board;
    int views = 20;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "render-board",
      "Render board views seen by a known camera (its distortion applied) as PNG files: a test bench for calibrate.\n"
      "Example: gaitlift render-board --camera camera.yaml -o views/ --board 9x6 --square 0.03 --views 20");
  sub->add_option("--camera", args->camera, "Camera file (OpenCV YAML/JSON, Tsai form, Calib.toml, .qca.txt) or 'paper'")->required();
  AddCameraNameOption(sub, &args->camera_name);
  sub->add_option("-o,--output", args->output, "Folder to write view_NN.png into")->required();
  AddBoardOptions(sub, &args->board);
  sub->add_option("--views", args->views, "Number of views")->capture_default_str()->check(CLI::Range(1, 200));
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream&) -> StatusOr<int> {
            GAITLIFT_ASSIGN_OR_RETURN(camera::CameraModel cam, LoadCamera(args->camera, args->camera_name));
            GAITLIFT_ASSIGN_OR_RETURN(const VisionApi* v, LoadVision());
            GAITLIFT_ASSIGN_OR_RETURN(vision::BoardSpec board, Board(*v, args->board));
            std::error_code ec;
            std::filesystem::create_directories(args->output, ec);
            if (!std::filesystem::is_directory(args->output)) return IoError(args->output + ": cannot create the folder");
            int k = 0;
            Progress progress{args->quiet, "render-board"};
            const auto poses = v->spread_board_poses(cam, board, args->views);
            for (const vision::BoardPose& pose : poses) {
              char name[32];
              std::snprintf(name, sizeof name, "view_%02d.png", k++);
              GAITLIFT_RETURN_IF_ERROR(
                  v->render_board_image((std::filesystem::path(args->output) / name).string(), cam, board, pose));
              progress(static_cast<size_t>(k), poses.size());
            }
            if (!args->quiet) out << "wrote " << k << " views to " << args->output << "\n";
            return 0;
          }};
}

Command AddTrackCommand(CLI::App& app) {
  struct Args {
    std::string video, output;
    std::vector<int> hues;
    vision::MarkerTrackOptions options;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "track",
      "Track coloured markers on hip, knee and ankle of both legs in a video (the paper's set-up) into a tracks CSV.\n"
      "Each marker has its own colour (default hues: LHip 0 red, LKnee 30 yellow, LAnkle 60 green, RHip 90 cyan,\n"
      "RKnee 120 blue, RAnkle 150 magenta; OpenCV hue 0..180). Hidden markers are left missing for the solver to fill.\n"
      "Example: gaitlift track walk.avi -o tracks.csv && gaitlift convert tracks.csv --camera camera.yaml -o walk.bvh");
  sub->add_option("video", args->video, "Video file (MJPG AVI, MP4, ...)")->required();
  sub->add_option("-o,--output", args->output, "Tracks CSV to write")->required();
  sub->add_option("--hues", args->hues, "Six hues: LHip LKnee LAnkle RHip RKnee RAnkle")->expected(6)->delimiter(',');
  sub->add_option("--hue-tolerance", args->options.hue_tolerance, "Hue band half-width")->capture_default_str();
  sub->add_option("--min-saturation", args->options.min_saturation, "Saturation floor, 0..255")->capture_default_str();
  sub->add_option("--min-value", args->options.min_value, "Brightness floor, 0..255")->capture_default_str();
  sub->add_option("--min-area", args->options.min_area_px, "Smallest marker blob, pixels")->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream&) -> StatusOr<int> {
            GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->output, {args->video}, "-o"));
            if (!args->hues.empty()) {
              for (size_t i = 0; i < 6; ++i) args->options.style.hues[i] = args->hues[i];
            }
            GAITLIFT_ASSIGN_OR_RETURN(const VisionApi* v, LoadVision());
            vision::MarkerTrackReport report;
            Progress progress{args->quiet, "track: frames"};
            GAITLIFT_ASSIGN_OR_RETURN(Tracks2d t, v->track_markers(args->video, args->options, &report, std::ref(progress)));
            GAITLIFT_RETURN_IF_ERROR(WriteFileAtomically(args->output, io::FormatTracksCsv(t)));
            if (!args->quiet) {
              out << "track: " << args->video << ": " << Count(static_cast<long long>(report.frames), "frame") << " at "
                  << FormatFixed(report.fps, 3) << " fps; markers found " << report.found
                  << ", partly hidden (dropped) " << report.occluded << ", not seen " << report.missing << "\nwrote "
                  << args->output << "\n";
            }
            return 0;
          }};
}

Command AddPreviewCommand(CLI::App& app) {
  struct Args {
    std::string joints, camera, camera_name, tracks, video, output;
    bool no_video = false, quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "preview",
      "Look at a reconstruction: the 3D legs re-projected over the video (or a blank image) with the tracked points,\n"
      "as OUT/preview.avi and OUT/contact_sheet.png, and plots OUT/angles.png (hip and knee flexion) and\n"
      "OUT/trajectories.png.\n"
      "Example: gaitlift preview joints.csv --camera camera.yaml --tracks tracks.csv --video walk.avi -o preview/");
  sub->add_option("joints", args->joints, "Joints CSV (from reconstruct or convert --joints-out)")->required();
  sub->add_option("--camera", args->camera, "The camera the joints were reconstructed with")->required();
  AddCameraNameOption(sub, &args->camera_name);
  sub->add_option("--tracks", args->tracks, "Tracks CSV to draw the tracked points from");
  sub->add_option("--video", args->video, "Video to draw over (frame numbers index its frames)");
  sub->add_option("-o,--output", args->output, "Folder to write into")->required();
  sub->add_flag("--no-video", args->no_video, "PNGs only");
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            GAITLIFT_ASSIGN_OR_RETURN(camera::CameraModel cam, LoadCamera(args->camera, args->camera_name));
            GAITLIFT_ASSIGN_OR_RETURN(JointTrajectories3d joints, io::ReadJointsCsv(args->joints, nullptr));
            std::optional<Tracks2d> tracks;
            if (!args->tracks.empty()) {
              GAITLIFT_ASSIGN_OR_RETURN(Tracks2d t, io::ReadTracksCsv(args->tracks, nullptr));
              tracks = std::move(t);
            }
            GAITLIFT_ASSIGN_OR_RETURN(const VisionApi* v, LoadVision());
            vision::PreviewOptions o;
            o.video = args->video;
            o.write_video = !args->no_video;
            GAITLIFT_ASSIGN_OR_RETURN(vision::PreviewFiles f,
                                      v->write_preview(args->output, cam, joints, tracks ? &*tracks : nullptr, o));
            for (const std::string& w : f.warnings) err << "warning: " << w << "\n";
            if (!args->quiet) {
              out << "preview: " << Count(static_cast<long long>(joints.num_frames()), "frame") << "\n";
              for (const std::string& p : {f.video, f.contact_sheet, f.angles, f.trajectories}) {
                if (!p.empty()) out << "wrote " << p << "\n";
              }
            }
            return 0;
          }};
}

}  // namespace gaitlift::cli
