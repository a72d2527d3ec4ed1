#include "solve_options.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <thread>

#include "ceres_plugin.h"
#include "gaitlift/core/heap.h"
#include "gaitlift/core/text.h"
#include "gaitlift/io/swap_repair.h"
#include "gaitlift/io/track_importers.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/reconstruct/self_calibration.h"
#include "progress.h"
#include "vision_plugin.h"

namespace gaitlift::cli {
namespace {
// Points may lie this part of the image's size outside it (detectors
// extrapolate a leg leaving the frame); this part of them further out means
// the tracks belong to another camera.
constexpr double kImageMargin = 0.05;
constexpr double kFarPointsAllowed = 0.05;
}  // namespace

StatusOr<camera::CameraModel> LoadCamera(const std::string& path, const std::string& camera_name, std::string* note) {
  if (path == "paper") return camera::PaperCamera();
  camera::CameraFileInfo info;
  GAITLIFT_ASSIGN_OR_RETURN(camera::CameraModel cam, camera::ReadCameraFile(path, camera_name, &info));
  if (note) {
    note->clear();
    if (!info.camera.empty()) {
      *note = "camera '" + info.camera + "' of " + path + " (" + info.format + ", " + std::to_string(info.cameras.size()) +
              (info.cameras.size() == 1 ? " camera" : " cameras") +
              (camera_name.empty() && info.cameras.size() > 1 ? "; --camera-name picks another" : "") + ")" +
              (cam.has_extrinsics ? "; its Z-up world turned Y-up, floor at y = 0" : "");
    }
  }
  return cam;
}

void AddCameraNameOption(CLI::App* sub, std::string* camera_name) {
  sub->add_option("--camera-name", *camera_name,
                  "Which camera of a file that holds several (a Calib.toml section such as cam_01, a Qualisys "
                  "serial); default the first");
}

void AddImportOptions(CLI::App* sub, std::string* format, std::string* keypoints, std::string* joint_map, double* fps) {
  const std::string g = "Tracker input";
  sub->add_option("--format", *format, "auto, csv, openpose (JSON file or folder), deeplabcut (CSV), mediapipe (.pbtxt file or folder)")
      ->capture_default_str()->group(g);
  sub->add_option("--keypoints", *keypoints, "OpenPose keypoint order: auto, body25, body25b")->capture_default_str()->group(g);
  sub->add_option("--joint-map", *joint_map, "Tracker names for joints, e.g. LHip=hip_l,LKnee=knee_l,LAnkle=ankle_l,...")->group(g);
  sub->add_option("--fps", *fps, "Frame rate for inputs without times")->capture_default_str()->group(g);
}

StatusOr<Tracks2d> LoadTracks(const std::string& path, const std::string& format, const std::string& keypoints,
                              const std::string& joint_map, double fps, int image_width, int image_height,
                              std::vector<std::string>* warnings, std::string* format_used) {
  io::TrackImportOptions o;
  GAITLIFT_ASSIGN_OR_RETURN(o.format, io::ParseTrackFormat(format));
  o.keypoints = keypoints;
  o.joint_map = joint_map;
  o.fps = fps;
  o.image_width_px = image_width;
  o.image_height_px = image_height;
  io::TrackFormat used = io::TrackFormat::kCsv;
  auto t = io::ReadTracks(path, o, warnings, &used);
  if (format_used) *format_used = io::TrackFormatName(used);
  return t;
}

std::string RepairSwaps(Tracks2d* tracks, bool keep) {
  if (keep) return "";
  io::SwapRepairReport report;
  io::RepairLeftRightSwaps(tracks, io::SwapRepairOptions(), &report);
  return report.Summary(*tracks);
}

void AddKeepSwapsFlag(CLI::App* sub, bool* keep) {
  sub->add_flag("--keep-swaps", *keep,
                "Do not repair left/right swaps (trackers swap the legs where they cross in a side view; by default "
                "gaitlift finds and undoes them and says where)")
      ->group("Tracker input");
}

void AddSolveOptions(CLI::App* sub, SolveArgs* a) {
  sub->add_option("tracks", a->tracks,
                  "Tracks: CSV (frame,time,LHip_x,LHip_y,LHip_conf,...), an OpenPose JSON folder, a DeepLabCut CSV "
                  "or MediaPipe landmarks")
      ->required();
  AddImportOptions(sub, &a->format, &a->keypoints, &a->joint_map, &a->fps);
  AddKeepSwapsFlag(sub, &a->keep_swaps);
  sub->add_option("--camera", a->camera,
                  "Camera file: OpenCV YAML/JSON (or the Tsai form), a Pose2Sim / Sports2D / anipose / FreeMoCap\n"
                  "Calib.toml, a Qualisys .qca.txt, or 'paper'; with extrinsics the output is in its world frame.\n"
                  "'auto' (with --image-size): no calibration, the camera estimated from the walk")
      ->required();
  sub->add_option("--image-size", a->image_size, "--camera auto: the video's size in pixels, WxH (e.g. 1280x720)");
  sub->add_option("--fov", a->fov_deg, "--camera auto: the horizontal field of view in degrees, if known (a hint)");
  sub->add_option("--video", a->video, "--camera auto: the video the tracks come from (gives the image size)");
  sub->add_option("--camera-out", a->camera_out,
                  "--camera auto: write the estimated camera here (OpenCV YAML, for --camera on the same camera's clips)");
  AddCameraNameOption(sub, &a->camera_name);
  sub->add_option("--frames", a->frames, "Solve only these frames, FIRST:LAST (inclusive frame numbers), e.g. 170:200");
  sub->add_flag("--force", a->force,
                "Write the result even when the quality gate finds it is not a walking person (the measures are\n"
                "printed; without --force such a fit exits with code 4 and writes nothing)");
  sub->add_option("--solver", a->solver, "robust (default, fast ML fit) or ga (the paper's genetic algorithm)")
      ->check(CLI::IsMember({"robust", "ga"}))
      ->capture_default_str();
  sub->add_option("--thigh", a->thigh_m, "Thigh length hip-knee, metres (with --shank)");
  sub->add_option("--shank", a->shank_m, "Shank length knee-ankle, metres (with --thigh)");
  sub->add_option("--height", a->height_m,
                  "Subject height, metres (limb lengths from Winter's ratios; with camera extrinsics weighed "
                  "with the floor)");
  sub->add_flag("--normalise,--normalize", a->normalise, "Output normalised units (leg length 1), as the paper's Fig. 7");
  sub->add_option("--noise-px", a->options.noise_px, "Expected tracking noise, pixels")->capture_default_str();
  sub->add_option("--window", a->options.window_s, "Heading window length, seconds")->capture_default_str();
  sub->add_option("--max-iterations", a->options.max_iterations, "Solver iterations at most")->capture_default_str();
  sub->add_option("--minimiser,--minimizer", a->minimiser,
                  "The robust solver's minimiser: own (sparse banded Cholesky, fast) or ceres (Ceres Solver's, the "
                  "reference: the same optimum, ~3x slower)")
      ->check(CLI::IsMember({"own", "ceres"}))
      ->capture_default_str();
  sub->add_option("--factor-order", a->factor_order,
                  "The own minimiser's elimination order: amd (approximate minimum degree, SuiteSparse's AMD) or time\n"
                  "(frame by frame: more fill where links span a gait cycle); for comparing them (docs/benchmarks.md).\n"
                  "The full-rate pass of 60-120 Hz input, whose frames link only to their neighbours, is always in time order")
      ->check(CLI::IsMember({"amd", "time"}))
      ->capture_default_str();
  sub->add_option("--threads", a->threads,
                  "Threads for the segments of long sequences and for writing the BVH (0: one per core); the output never depends on it")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  sub->add_option("--seed", a->options.seed, "Seed of the GA")->capture_default_str();
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  const std::string adv = "Solver priors (advanced)";
  sub->add_option("--prior-tilt-deg", a->options.max_tilt_deg, "Leg plane tilt from vertical, each leg, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-tilt-mean-deg", a->options.tilt_mean_deg,
                  "Leg plane tilt mean, degrees (negative: feet in under the body)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-stance-width-deg", a->options.stance_width_deg,
                  "The two leg planes' mean tilt (the stance width) about that mean, 1 sigma (Cauchy; "
                  "--prior-tilt-deg / sqrt(2) or more: off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-walk-stance-deg", a->options.walk_stance_deg,
                  "The walk's own stance (one mean tilt for the whole walk, found from the tracks) about "
                  "--prior-tilt-mean-deg, 1 sigma (0: held at that mean)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-stance-tilt-deg", a->options.stance_tilt_deg,
                  "Where one leg stands alone, how much further in the stance leg tilts than the swing leg, degrees "
                  "(the hip over the foot): the centre of the walk's own parting, found where the images show it, "
                  "3 deg 1 sigma; 0 off")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-leg-yaw-deg", a->options.leg_yaw_deg,
                  "Leg plane turn from the heading plus the leg's splay, each window, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-splay-deg", a->options.splay_deg,
                  "Each leg plane's mean turn outwards from the pelvis heading over the sequence, 1 sigma (0 off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-pelvis-yaw-deg", a->options.pelvis_yaw_deg, "Pelvis turn from the heading, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-travel-deg", a->options.travel_heading_deg, "Heading from the hips' travel, 1 sigma (0 off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-pelvis-roll-deg", a->options.pelvis_roll_deg, "Pelvis obliquity, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-hip-accel", a->options.hip_accel_m_s2,
                  "Mid-hip acceleration, m/s^2, 1 sigma (0: 3.6 with limb lengths, 3 with the scale from the floor)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-pendulum", a->options.pendulum_legs,
                  "The mid-hip swings as an inverted pendulum this many leg lengths high over the stance ankles "
                  "(its acceleration's centre for --prior-hip-accel; 0 off: about zero)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-joint-accel", a->options.joint_accel_rad_s2, "Joint angular acceleration, rad/s^2, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-pelvis-accel", a->options.pelvis_accel_rad_s2,
                  "Pelvis yaw and roll angular acceleration, rad/s^2, 1 sigma")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-floor-m", a->options.floor_sigma_m, "Stance ankle height spread, m, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option(
         "--prior-floor-below-m", a->options.floor_below_sigma_m,
         "With --thigh/--shank: the same below the stance height (heel-off lifts the ankle, nothing lowers it), "
         "m, 1 sigma (0: as --prior-floor-m)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-toe-floor-m", a->options.toe_floor_sigma_m,
                  "With --thigh/--shank, extrinsics and the toes tracked: the lower toe's height over the floor, m, "
                  "1 sigma (0 off)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-cycle-deg", a->options.cycle_sigma_deg,
                  "Legs partly seen or seen head-on repeat their angles one gait cycle away, degrees, 1 sigma (0 off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-thigh-sum-deg", a->options.thigh_sum_sigma_deg,
                  "Seen head-on: the thighs' angles sum to their median, degrees, 1 sigma (0 off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-foot-deg", a->options.foot_angle_sigma_deg,
                  "Seen head-on: the foot keeps its median angle to the shank, degrees, 1 sigma (0 off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-stance-slip", a->options.stance_slip_m_s,
                  "Stance ankle sliding speed, m/s, 1 sigma (0 off)")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-floor-change-m", a->options.floor_change_m,
                  "Stance height drift per window, m, 1 sigma (0: 0.00125 with limb lengths, 0.003 where the floor "
                  "found rises or falls 2 cm or more, 0.002 with the scale from the floor)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--prior-floor-level-m", a->options.floor_level_m,
                  "Extrinsics, no limb lengths: the stance height's distance from the known floor, m, 1 sigma")
      ->capture_default_str()->group(adv);
  sub->add_option("--prior-thigh-ratio-sigma", a->options.thigh_ratio_sigma,
                  "With --thigh/--shank from a tape measure and tracks from a 2D detector (its joint centres lie "
                  "elsewhere): the thigh's share of the leg may move by this fraction, 1 sigma (0.01 suits; 0 holds "
                  "the lengths as given)")
      ->capture_default_str()
      ->group(adv);
  sub->add_option("--segment", a->options.segment_s, "Long sequences: solve in segments of this many seconds")
      ->capture_default_str()->group(adv);
  sub->add_option("--robust-loss-px", a->options.robust_loss_px, "Cauchy loss scale, pixels")
      ->capture_default_str()->group(adv);
}

int CoreCount() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

StatusOr<Tracks2d> SelectFrames(const Tracks2d& tracks, const std::string& range, const std::string& name) {
  const size_t colon = range.find(':');
  const auto first = colon == std::string::npos ? std::nullopt : ParseInt(Trim(range.substr(0, colon)));
  const auto last = colon == std::string::npos ? std::nullopt : ParseInt(Trim(range.substr(colon + 1)));
  if (!first || !last || *last < *first) {
    return InvalidArgument("--frames: '" + range + "' is not FIRST:LAST (frame numbers, FIRST <= LAST)");
  }
  Tracks2d out;
  out.has_joint = tracks.has_joint;
  for (size_t f = 0; f < tracks.num_frames(); ++f) {
    if (tracks.frames[f] < *first || tracks.frames[f] > *last) continue;
    out.frames.push_back(tracks.frames[f]);
    out.times_s.push_back(tracks.times_s[f]);
    out.points.push_back(tracks.points[f]);
  }
  if (out.num_frames() == 0) {
    return InvalidArgument("--frames " + range + ": " + name + " has no frame in that range (its frames are " +
                           std::to_string(tracks.frames.empty() ? 0 : tracks.frames.front()) + " to " +
                           std::to_string(tracks.frames.empty() ? 0 : tracks.frames.back()) + ")");
  }
  return out;
}

StatusOr<std::pair<int, int>> ParseImageSize(const std::string& text) {
  const size_t x = ToLower(text).find('x');
  const auto w = x == std::string::npos ? std::nullopt : ParseInt(Trim(std::string_view(text).substr(0, x)));
  const auto h = x == std::string::npos ? std::nullopt : ParseInt(Trim(std::string_view(text).substr(x + 1)));
  if (text.empty()) return InvalidArgument("--camera auto: needs --image-size WxH (the video's size in pixels, e.g. 1280x720)");
  if (!w || !h || *w <= 0 || *h <= 0 || *w > 100000 || *h > 100000) {
    return InvalidArgument("--image-size: '" + text + "' is not WxH in pixels (e.g. 1280x720)");
  }
  return std::pair<int, int>(static_cast<int>(*w), static_cast<int>(*h));
}

Status PrepareSolveOptions(SolveArgs& a) {
  a.options.solver = a.solver == "ga" ? reconstruct::SolverKind::kGa : reconstruct::SolverKind::kRobust;
  a.options.ceres_minimiser = a.minimiser == "ceres";
  if (a.options.ceres_minimiser) GAITLIFT_RETURN_IF_ERROR(InstallReferenceMinimiser());
  a.options.factor_in_time_order = a.factor_order == "time";
  if (a.thigh_m > 0 || a.shank_m > 0) {
    a.options.thigh_m = a.thigh_m;
    a.options.shank_m = a.shank_m;
    if (!(a.thigh_m > 0) || !(a.shank_m > 0)) return InvalidArgument("--thigh and --shank: give both (metres)");
  }
  if (a.height_m != 0) a.options.height_m = a.height_m;
  a.options.normalise = a.normalise;
  a.options.num_threads = a.threads > 0 ? a.threads : CoreCount();
  return a.options.Validate();
}

Status CheckTracksInImage(const Tracks2d& tracks, const camera::CameraModel& cam, const std::string& name,
                          std::vector<std::string>* warnings) {
  const double w = cam.image_width_px, h = cam.image_height_px;
  const double mx = kImageMargin * w, my = kImageMargin * h;
  size_t points = 0, outside = 0, far = 0;
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (const auto& row : tracks.points) {
    for (const Observation2d& o : row) {
      if (!o.valid()) continue;
      ++points;
      lo_x = std::min(lo_x, o.x_px);
      hi_x = std::max(hi_x, o.x_px);
      lo_y = std::min(lo_y, o.y_px);
      hi_y = std::max(hi_y, o.y_px);
      // Pixel centres run from 0 to size - 1; a detector may place a point a little beyond.
      const bool in = o.x_px >= -0.5 && o.x_px <= w - 0.5 && o.y_px >= -0.5 && o.y_px <= h - 0.5;
      const bool near = o.x_px >= -mx && o.x_px <= w + mx && o.y_px >= -my && o.y_px <= h + my;
      outside += !in;
      far += !near;
    }
  }
  const auto size = [](double a, double b) { return std::to_string(static_cast<long long>(std::ceil(a))) + "x" +
                                                    std::to_string(static_cast<long long>(std::ceil(b))); };
  const std::string image = std::to_string(cam.image_width_px) + "x" + std::to_string(cam.image_height_px);
  if (far > kFarPointsAllowed * static_cast<double>(points)) {
    return InvalidArgument(name + ": " + std::to_string(far) + " of " + std::to_string(points) +
                           " points lie more than 5 % outside the camera's " + image + " image (the tracks span x " +
                           FormatFixed(lo_x, 0) + " to " + FormatFixed(hi_x, 0) + ", y " + FormatFixed(lo_y, 0) + " to " +
                           FormatFixed(hi_y, 0) + ", an image of at least " + size(hi_x + 1, hi_y + 1) +
                           "): these tracks were made with another camera; give its calibration");
  }
  if (outside > 0 && warnings) {
    warnings->push_back(name + ": " + std::to_string(outside) + " of " + std::to_string(points) +
                        " points lie outside the camera's " + image + " image (x " + FormatFixed(lo_x, 0) + " to " +
                        FormatFixed(hi_x, 0) + ", y " + FormatFixed(lo_y, 0) + " to " + FormatFixed(hi_y, 0) +
                        "); kept as observed");
  }
  return Status::Ok();
}

StatusOr<JointTrajectories3d> SolveTracks(Tracks2d tracks, const camera::CameraModel& cam, const SolveArgs& a,
                                          const std::string& name, SolveOutcome* outcome,
                                          const reconstruct::ProgressCallback& progress) {
  GAITLIFT_RETURN_IF_ERROR(CheckTracksInImage(tracks, cam, name, &outcome->warnings));
  if (!a.frames.empty()) {
    GAITLIFT_ASSIGN_OR_RETURN(tracks, SelectFrames(tracks, a.frames, name));
  }
  outcome->swaps = RepairSwaps(&tracks, a.keep_swaps);
  auto joints = reconstruct::ReconstructLegs(tracks, cam, a.options, &outcome->report, progress);
  if (!joints.ok()) return joints.status().WithPrefix(name);
  const reconstruct::QualityReport& q = outcome->report.quality;
  if (!q.passed()) {
    std::string more = q.failures.size() > 1 ? " (and " + std::to_string(q.failures.size() - 1) + " more: " : "";
    for (size_t k = 1; k < q.failures.size(); ++k) more += (k > 1 ? "; " : "") + q.failures[k];
    if (!more.empty()) more += ")";
    if (!a.force) {
      const std::string hint = q.tracks_misfit ? "; the tracks do not fit one walking person seen by this camera "
                                                 "(check the camera file, --fps and that one person is tracked)"
                                               : "";
      return QualityGateFailed(name + ": quality gate: " + q.failures[0] + more + hint +
                               ", or --force to write anyway");
    }
    outcome->forced = name + ": quality gate failed, written anyway (--force): " + q.failures[0] + more;
  }
  return joints;
}

StatusOr<JointTrajectories3d> RunSolve(SolveArgs& a, std::ostream& out, std::ostream& err,
                                       reconstruct::ReconstructionReport* report) {
  GAITLIFT_RETURN_IF_ERROR(PrepareSolveOptions(a));
  {
    // A large input's working set from the heap, in huge pages (heap.h).
    std::error_code size_error;
    const std::uintmax_t input_bytes = std::filesystem::file_size(a.tracks, size_error);
    if (!size_error) ConfigureHeapForInput(static_cast<std::size_t>(input_bytes));
  }
  std::string camera_note;
  const bool automatic = a.camera == "auto";
  if (!automatic && !a.camera_out.empty()) {
    return InvalidArgument("--camera-out: only with --camera auto (it writes the camera estimated from the walk)");
  }
  camera::CameraModel cam;
  if (automatic) {
    using Size = std::pair<int, int>;
    Size size;
    if (a.image_size.empty() && !a.video.empty()) {
      GAITLIFT_ASSIGN_OR_RETURN(const VisionApi* v, LoadVision());
      GAITLIFT_ASSIGN_OR_RETURN(size, v->video_frame_size(a.video));
    } else {
      GAITLIFT_ASSIGN_OR_RETURN(size, ParseImageSize(a.image_size));
    }
    cam.image_width_px = size.first;
    cam.image_height_px = size.second;
  } else {
    GAITLIFT_ASSIGN_OR_RETURN(cam, LoadCamera(a.camera, a.camera_name, &camera_note));
  }
  std::vector<std::string> warnings;
  GAITLIFT_ASSIGN_OR_RETURN(Tracks2d tracks, LoadTracks(a.tracks, a.format, a.keypoints, a.joint_map, a.fps,
                                                         cam.image_width_px, cam.image_height_px, &warnings, nullptr));
  if (automatic) {
    reconstruct::SelfCalibrationOptions so;
    so.image_width_px = cam.image_width_px;
    so.image_height_px = cam.image_height_px;
    if (a.fov_deg > 0) so.fov_deg = a.fov_deg;
    Progress calibrating{a.quiet, "camera: search steps"};
    Tracks2d repaired = tracks;
    RepairSwaps(&repaired, a.keep_swaps);
    auto estimate = reconstruct::EstimateCamera(repaired, a.options, so, std::ref(calibrating));
    if (!estimate.ok()) return estimate.status().WithPrefix(a.tracks);
    cam = estimate->camera;
    camera_note = estimate->Summary();
    if (!a.camera_out.empty()) {
      GAITLIFT_ASSIGN_OR_RETURN(a.camera_out_yaml,
                                camera::FormatCameraYaml(cam, "gaitlift --camera auto on " + a.tracks + ": " + camera_note));
    }
    for (const std::string& n : estimate->notes) warnings.push_back(n);
  }
  Progress progress{a.quiet, "reconstruct: segments solved"};
  SolveOutcome outcome;
  auto joints = SolveTracks(std::move(tracks), cam, a, a.tracks, &outcome, std::ref(progress));
  *report = outcome.report;
  const bool failed_gate = !joints.ok() && joints.status().code() == StatusCode::kQualityGate;
  if (!a.quiet || failed_gate || !outcome.forced.empty()) {
    for (const std::string& w : warnings) err << "warning: " << w << "\n";
    for (const std::string& w : outcome.warnings) err << "warning: " << w << "\n";
    for (const std::string& w : report->warnings) err << "warning: " << w << "\n";
  }
  if (!a.quiet && (joints.ok() || failed_gate)) {
    if (!camera_note.empty()) out << camera_note << "\n";
    if (!outcome.swaps.empty()) out << outcome.swaps << "\n";
    out << report->BriefReport() << "\n" << report->quality.Summary() << "\n";
  }
  if (!outcome.forced.empty()) err << "warning: " << outcome.forced << "\n";
  return joints;
}

void AppendCameraOut(const SolveArgs& a, std::vector<PendingFile>* files) {
  if (!a.camera_out.empty() && !a.camera_out_yaml.empty()) files->push_back({a.camera_out, a.camera_out_yaml});
}

}  // namespace gaitlift::cli
