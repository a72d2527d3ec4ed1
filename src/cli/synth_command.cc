// gaitlift synth: 2D tracks (and the 3D truth) from a motion-capture BVH.
#include <filesystem>
#include <ostream>

#include "command_registry.h"
#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/core/text.h"
#include "gaitlift/io/bvh_document.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/synth/mocap_joints.h"
#include "gaitlift/synth/synth.h"
#include "solve_options.h"
#include "vision_plugin.h"

namespace gaitlift::cli {
namespace {

// --repeat-to: a join whose poses lie further apart than this (RMS, m) is
// named in the summary. Straight and turning walks of ../shared/data/mocap
// join at 5-14 mm; a clip without a whole cycle, at 10 cm or more.
constexpr double kJumpyJoin_m = 0.03;

struct SynthArgs {
  std::string mocap, camera = "paper", camera_name, output, truth, camera_out, units, video;
  synth::SynthOptions options;
  synth::CameraPlacement placement;
  synth::PathOptions path;
  std::string path_name = "as-recorded";
  bool keep_first_frame = false;
  bool quiet = false;
};

std::string DefaultCameraOut(const std::string& tracks) {
  std::filesystem::path p(tracks);
  return (p.parent_path() / (p.stem().string() + ".camera.yaml")).string();
}

StatusOr<int> RunSynth(const SynthArgs& a, std::ostream& out) {
  GAITLIFT_RETURN_IF_ERROR(a.options.Validate());
  GAITLIFT_RETURN_IF_ERROR(a.placement.Validate());
  synth::PathOptions path = a.path;
  const std::string path_name = ToLower(a.path_name);
  if (path_name == "circle") path.kind = synth::PathOptions::Kind::kCircle;
  else if (path_name == "circle-planted") path.kind = synth::PathOptions::Kind::kCirclePlanted;
  else if (path_name != "as-recorded") {
    return InvalidArgument("--path: '" + a.path_name + "' is not as-recorded, circle or circle-planted");
  }
  GAITLIFT_RETURN_IF_ERROR(path.Validate());
  synth::MocapOptions mo;
  mo.keep_first_frame = a.keep_first_frame;
  if (!a.units.empty()) {
    const std::string u = ToLower(a.units);
    if (u == "m") mo.metres_per_unit = 1.0;
    else if (u == "cm") mo.metres_per_unit = 0.01;
    else if (u == "inch" || u == "in") mo.metres_per_unit = 0.0254;
    else if (u == "cmu") mo.metres_per_unit = 0.0254 / 0.45;
    else if (const auto v = ParseDouble(u); v && *v > 0 && std::isfinite(*v)) mo.metres_per_unit = *v;
    else return InvalidArgument("--units: '" + a.units + "' is not m, cm, inch, cmu or a number of metres per unit");
  }
  GAITLIFT_ASSIGN_OR_RETURN(camera::CameraModel cam, LoadCamera(a.camera, a.camera_name));
  GAITLIFT_ASSIGN_OR_RETURN(io::bvh::Document doc, io::bvh::ReadBvh(a.mocap));
  synth::MocapReport mocap_report;
  auto recorded = synth::MocapToJoints(doc, mo, &mocap_report);
  if (!recorded.ok()) return recorded.status().WithPrefix(a.mocap);
  synth::WalkGeometry walk;
  const JointTrajectories3d laid = synth::LayOnPath(*recorded, path, &walk);
  const JointTrajectories3d* truth = &laid;

  std::vector<PendingFile> files;
  const bool placed = !cam.has_extrinsics;
  std::string cam_path;
  if (placed) {
    cam = synth::PlaceCamera(cam, walk, a.placement);
    cam_path = a.camera_out.empty() ? DefaultCameraOut(a.output) : a.camera_out;
    GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(cam_path, {a.mocap, a.camera, a.output}, "camera output"));
  }
  synth::SynthReport report;
  GAITLIFT_ASSIGN_OR_RETURN(Tracks2d tracks, synth::SynthesiseTracks(*truth, cam, a.options, &report));
  if (report.observations == 0) {
    return FailedPrecondition("no joint is visible from this camera (all " + std::to_string(report.offscreen) +
                              " points are outside the image or behind it); check the camera pose or --distance");
  }
  std::string grown;
  if (placed && a.options.keep_offscreen) {
    // Points kept outside the image: a wider sensor with the same lens, its
    // image grown (and the pixels shifted) so that every point lies on it.
    double lo_x = 0, lo_y = 0, hi_x = cam.image_width_px - 1.0, hi_y = cam.image_height_px - 1.0;
    for (const auto& row : tracks.points) {
      for (const Observation2d& o : row) {
        if (!o.valid()) continue;
        lo_x = std::min(lo_x, o.x_px);
        lo_y = std::min(lo_y, o.y_px);
        hi_x = std::max(hi_x, o.x_px);
        hi_y = std::max(hi_y, o.y_px);
      }
    }
    const double dx = std::ceil(-lo_x), dy = std::ceil(-lo_y);
    if (dx > 0 || dy > 0 || hi_x > cam.image_width_px - 1.0 || hi_y > cam.image_height_px - 1.0) {
      for (auto& row : tracks.points) {
        for (Observation2d& o : row) {
          if (!o.valid()) continue;
          o.x_px += dx;
          o.y_px += dy;
        }
      }
      cam.cx_px += dx;
      cam.cy_px += dy;
      cam.image_width_px = static_cast<int>(std::ceil(hi_x + dx)) + 1;
      cam.image_height_px = static_cast<int>(std::ceil(hi_y + dy)) + 1;
      grown = " (--keep-offscreen: its image grown to " + std::to_string(cam.image_width_px) + "x" +
              std::to_string(cam.image_height_px) + " so that every point lies on it)";
    }
  }
  if (placed) {
    // The clip's file name, not its path: the camera file may be committed or shared.
    const std::string clip_name = std::filesystem::path(a.mocap).filename().string();
    GAITLIFT_ASSIGN_OR_RETURN(std::string yaml,
                              camera::FormatCameraYaml(cam, "camera placed by gaitlift synth beside " + clip_name + grown));
    files.push_back({cam_path, yaml});
  }
  files.insert(files.begin(), PendingFile{a.output, io::FormatTracksCsv(tracks)});
  if (!a.truth.empty()) files.push_back({a.truth, io::FormatJointsCsv(*truth)});
  if (!a.video.empty()) {
    GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(a.video, {a.mocap, a.camera, a.output, a.truth, cam_path}, "--video"));
    GAITLIFT_ASSIGN_OR_RETURN(const VisionApi* v, LoadVision());
    GAITLIFT_RETURN_IF_ERROR(v->render_marker_video(a.video, cam, *truth, vision::MarkerStyle()));
  }
  GAITLIFT_RETURN_IF_ERROR(WriteFilesAtomically(files));
  if (a.quiet) return 0;

  out << "synth: " << a.mocap << ": " << doc.joints.size() << " joints, "
      << Count(static_cast<long long>(truth->num_frames()), "frame") << " at " << FormatFixed(1.0 / doc.frame_time_s, 3)
      << " fps\n";
  for (const std::string& n : mocap_report.notes) out << "  " << n << "\n";
  if (placed) {
    const Eigen::Vector3d c = cam.CentreInWorld();
    if (path.kind != synth::PathOptions::Kind::kAsRecorded) {
      out << "  path: a circle of radius " << FormatFixed(path.radius_m, 2) << " m (positive turns left)\n";
    }
    out << "  camera: " << (a.placement.pitch_deg == 0 ? std::string("level") : "pitched " + FormatFixed(a.placement.pitch_deg, 1) + " deg down")
        << ", " << FormatFixed(a.placement.distance_m, 2) << " m from the middle of the walk, yaw "
        << FormatFixed(a.placement.yaw_deg, 1) << " deg to the walking direction, centre (" << FormatFixed(c.x(), 3)
        << ", " << FormatFixed(c.y(), 3) << ", " << FormatFixed(c.z(), 3) << ") m; written to " << cam_path << grown
        << "\n";
  }
  if (path.repeat_to_frames > 0) {
    // How well the looped stretch's ends join (the repeats jump by about this at every join).
    const synth::CycleStretch c = synth::FindCycleStretch(*recorded);
    out << "  repeats: frames " << c.first << "-" << c.end << " of the clip looped, their end poses "
        << FormatFixed(1000.0 * c.mismatch_m, 0) << " mm apart (RMS over the leg joints, heading taken out)"
        << (c.mismatch_m > kJumpyJoin_m ? ": the clip has no whole gait cycle whose ends match, the repeats jump" : "")
        << "\n";
  }
  out << "  points: " << report.observations << " observed, " << report.offscreen << " outside the image, "
      << report.dropped << " dropped, " << report.outliers << " mistracked, " << report.swapped_frames
      << " frames with swapped lower legs; noise "
      << FormatFixed(a.options.noise_px, 2) << " px, seed " << a.options.seed << "\n";
  out << "  wrote " << a.output << (a.truth.empty() ? "" : " and " + a.truth) << (a.video.empty() ? "" : " and " + a.video)
      << "\n";
  return 0;
}

}  // namespace

Command AddSynthCommand(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Make 2D tracks of a motion-capture BVH seen by a camera (the bench for reconstruction).\n"
      "Without extrinsics in the camera file, a level camera is placed beside the walk and written\n"
      "next to the tracks (TRACKS.camera.yaml).\n"
      "Example: gaitlift synth walk.bvh --camera paper -o tracks.csv --truth truth.csv --noise-px 1 --yaw 60");
  sub->add_option("mocap", args->mocap, "Motion-capture BVH (any rotation order, cm/inch/CMU units, Z-up rigs)")
      ->required();
  sub->add_option("--camera", args->camera,
                  "Camera file (OpenCV YAML/JSON or Tsai form), or 'paper' for the paper's 640x480 camera")
      ->capture_default_str();
  AddCameraNameOption(sub, &args->camera_name);
  sub->add_option("-o,--output", args->output, "Tracks CSV to write")->required();
  sub->add_option("--truth", args->truth, "Also write the 3D ground-truth joints CSV (metres)");
  sub->add_option("--video", args->video,
                  "Also render a marker video (MJPG AVI) of the motion: one coloured disc per joint, as `track` reads");
  sub->add_option("--camera-out", args->camera_out, "Where to write the placed camera (default TRACKS.camera.yaml)");
  sub->add_option("--noise-px", args->options.noise_px, "Gaussian pixel noise, standard deviation")
      ->capture_default_str();
  sub->add_option("--seed", args->options.seed, "Random seed (same seed, same tracks)")->capture_default_str();
  sub->add_option("--dropout", args->options.dropout, "Probability that a point is missing")->capture_default_str();
  sub->add_option("--outliers", args->options.outlier_fraction, "Probability that a point is a gross mistrack")
      ->capture_default_str();
  sub->add_option("--outlier-px", args->options.outlier_px, "How far a mistrack moves the point, pixels")
      ->capture_default_str();
  sub->add_option("--distance", args->placement.distance_m, "Placed camera: metres from the middle of the walk")
      ->capture_default_str();
  sub->add_option("--yaw", args->placement.yaw_deg, "Placed camera: degrees between view and walking direction (90 = side)")
      ->capture_default_str();
  sub->add_option("--cam-height,--camera-height", args->placement.camera_height_m,
                  "Placed camera: height of the optical centre above the floor, metres")
      ->capture_default_str();
  sub->add_option("--pitch", args->placement.pitch_deg, "Placed camera: degrees the optical axis is tilted down (negative: up)")
      ->capture_default_str();
  sub->add_option("--path", args->path_name,
                  "Lay the walk on a path first: as-recorded; circle (each frame turned about the vertical by its\n"
                  "arc angle, so the recorded gait follows a circle; the camera's middle is its centre); or\n"
                  "circle-planted (each joint turned by its own arc angle, limbs then made rigid again: planted\n"
                  "feet stay planted and the legs turn against the pelvis, as walking round a bend)")
      ->capture_default_str();
  sub->add_option("--radius", args->path.radius_m, "--path circle: radius in metres (negative turns right)")
      ->capture_default_str();
  sub->add_flag("!--no-lean", args->path.lean,
                "--path circle: keep the walker upright (by default it leans into the bend, atan(v^2 / (g r)))");
  sub->add_option("--hip-width", args->path.hip_width_m,
                  "Move the legs along the pelvis axis so the hip joints are this far apart (m; 0 = as recorded):\n"
                  "other skeletons and trackers put \"the hip\" elsewhere")
      ->capture_default_str();
  sub->add_option("--repeat-to", args->path.repeat_to_frames,
                  "Loop whole gait cycles of the clip (the stretch whose last pose best matches its first, the\n"
                  "heading taken out; the summary says how far apart they are) until the walk has this many\n"
                  "frames, each repeat carrying on from where the last ended (a walk that curves has its turn\n"
                  "taken out evenly over the stretch, so the repeats join without turning back)")
      ->capture_default_str();
  sub->add_flag("--treadmill", args->path.treadmill, "Walk in place: take the mean travel along the walking direction out");
  sub->add_option("--leg-splay", args->path.leg_splay_deg,
                  "Turn each leg outwards about the vertical through its hip by this many degrees (a hip's\n"
                  "external rotation; the leg planes then splay from the pelvis's heading)")
      ->capture_default_str();
  sub->add_option("--detector-bias", args->options.detector_bias,
                  "Real-detector model: each kind of joint's centre offset in the body's frame by this fraction\n"
                  "of the leg length (1 sigma per axis, mirrored between the legs), e.g. 0.03")
      ->capture_default_str();
  sub->add_option("--detector-jitter-px", args->options.detector_jitter_px,
                  "Real-detector model: jitter correlated over ~0.1 s, pixels (1 sigma)")
      ->capture_default_str();
  sub->add_option("--swap-rate", args->options.swap_rate,
                  "Real-detector model: probability that a crossing of the ankles in the image swaps the lower\n"
                  "legs' labels (until a later crossing swaps them back)")
      ->capture_default_str();
  sub->add_option("--units", args->units, "BVH units: m, cm, inch, cmu or metres per unit (default: guessed)");
  sub->add_flag("--keep-first-frame", args->keep_first_frame, "Never drop a T-pose first frame");
  sub->add_flag("--keep-offscreen", args->options.keep_offscreen, "Keep points outside the image");
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return {sub, [args](std::ostream& out, std::ostream&) -> StatusOr<int> {
            GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->output, {args->mocap, args->camera}, "-o"));
            if (!args->truth.empty()) {
              GAITLIFT_RETURN_IF_ERROR(CheckOutputPath(args->truth, {args->mocap, args->camera, args->output}, "--truth"));
              if (args->truth == args->output) return InvalidArgument("--truth: must differ from -o");
            }
            return RunSynth(*args, out);
          }};
}

}  // namespace gaitlift::cli
