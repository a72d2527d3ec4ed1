#include "gaitlift/reconstruct/leg_reconstructor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "ga_sequence.h"
#include "gaitlift/core/anthropometry.h"
#include "gaitlift/core/text.h"
#include "robust_solver.h"

namespace gaitlift::reconstruct {
namespace {
using anthropometry::kShankPerHeight;
using anthropometry::kThighPerHeight;
constexpr double kAnkleHeightPerLeg = anthropometry::kAnkleHeightPerHeight / anthropometry::kLegPerHeight;
// Warn where an ankle is unseen in at least this share of the frames written
// (and there are this many): on the bench's turns with the feet below the
// image (27-83 % of the frames) the fits' unseen ankles were 88 mm off at the
// median, the seen ones 28 (docs/benchmarks.md, "Feet below the image").
constexpr double kAnkleWarningFraction = 0.2;
constexpr size_t kAnkleWarningMinFrames = 10;
}  // namespace

Status LegReconstructorOptions::Validate() const {
  if (thigh_m.has_value() != shank_m.has_value()) return InvalidArgument("--thigh and --shank: give both or neither");
  if (thigh_m && (!(*thigh_m > 0.05 && *thigh_m < 2.0) || !(*shank_m > 0.05 && *shank_m < 2.0))) {
    return InvalidArgument("--thigh/--shank: limb lengths must be in metres, between 0.05 and 2");
  }
  if (height_m && !(*height_m > 0.3 && *height_m < 3.0)) return InvalidArgument("--height: must be in metres, between 0.3 and 3");
  if (height_m && thigh_m) return InvalidArgument("--height: give either --height or --thigh/--shank, not both");
  if (!(noise_px > 0) || !std::isfinite(noise_px)) return InvalidArgument("--noise-px: must be > 0");
  if (!(window_s > 0.05) || !std::isfinite(window_s)) return InvalidArgument("--window: must be more than 0.05 s");
  if (max_iterations < 1) return InvalidArgument("--max-iterations: must be >= 1");
  GAITLIFT_RETURN_IF_ERROR(quality.Validate());
  if (num_threads < 1) return InvalidArgument("--threads: must be >= 1");
  if (!(segment_s >= 2.0) || !std::isfinite(segment_s)) return InvalidArgument("--segment: must be at least 2 seconds");
  const std::pair<const char*, double> sigmas[] = {{"--robust-loss-px", robust_loss_px},
                                                   {"--prior-tilt-deg", max_tilt_deg},
                                                   {"--prior-stance-width-deg", stance_width_deg},
                                                   {"--prior-leg-yaw-deg", leg_yaw_deg},
                                                   {"--prior-pelvis-yaw-deg", pelvis_yaw_deg},
                                                   {"--prior-pelvis-roll-deg", pelvis_roll_deg},
                                                   {"--prior-joint-accel", joint_accel_rad_s2},
                                                   {"--prior-pelvis-accel", pelvis_accel_rad_s2},
                                                   {"--prior-floor-m", floor_sigma_m},
                                                   {"--prior-floor-level-m", floor_level_m}};
  for (const auto& [flag, v] : sigmas) {
    if (!(v > 0) || !std::isfinite(v)) return InvalidArgument(std::string(flag) + ": must be a number > 0");
  }
  for (const auto& [flag, v] :
       {std::pair{"--prior-hip-accel", hip_accel_m_s2}, {"--prior-floor-change-m", floor_change_m}}) {
    if (!(v >= 0) || !std::isfinite(v))
      return InvalidArgument(std::string(flag) + ": must be a number >= 0 (0 = default)");
  }
  if (!(toe_floor_sigma_m >= 0) || !std::isfinite(toe_floor_sigma_m)) {
    return InvalidArgument("--prior-toe-floor-m: must be a number >= 0 (0 = off)");
  }
  if (!(std::abs(stance_tilt_deg) <= 30)) return InvalidArgument("--prior-stance-tilt-deg: must be between -30 and 30");
  if (!(walk_stance_deg >= 0) || !std::isfinite(walk_stance_deg)) {
    return InvalidArgument("--prior-walk-stance-deg: must be a number >= 0 (0 = held at --prior-tilt-mean-deg)");
  }
  if (!(pendulum_legs == 0 || (pendulum_legs >= 0.5 && pendulum_legs <= 2))) {
    return InvalidArgument("--prior-pendulum: must be 0 (off) or between 0.5 and 2 leg lengths");
  }
  if (!(floor_below_sigma_m >= 0) || !std::isfinite(floor_below_sigma_m)) {
    return InvalidArgument("--prior-floor-below-m: must be a number >= 0 (0 = as --prior-floor-m)");
  }
  if (!(std::abs(tilt_mean_deg) <= 30)) return InvalidArgument("--prior-tilt-mean-deg: must be between -30 and 30");
  if (!(travel_heading_deg >= 0) || !std::isfinite(travel_heading_deg)) {
    return InvalidArgument("--prior-travel-deg: must be a number >= 0 (0 = off)");
  }
  if (!(cycle_sigma_deg >= 0) || !std::isfinite(cycle_sigma_deg)) {
    return InvalidArgument("--prior-cycle-deg: must be a number >= 0 (0 = off)");
  }
  if (!(thigh_sum_sigma_deg >= 0) || !std::isfinite(thigh_sum_sigma_deg)) {
    return InvalidArgument("--prior-thigh-sum-deg: must be a number >= 0 (0 = off)");
  }
  if (!(foot_angle_sigma_deg >= 0) || !std::isfinite(foot_angle_sigma_deg)) {
    return InvalidArgument("--prior-foot-deg: must be a number >= 0 (0 = off)");
  }
  if (!(splay_deg >= 0) || !std::isfinite(splay_deg)) return InvalidArgument("--prior-splay-deg: must be a number >= 0 (0 = off)");
  if (!(thigh_ratio_sigma >= 0 && thigh_ratio_sigma < 0.5)) {
    return InvalidArgument("--prior-thigh-ratio-sigma: must be a number from 0 (held as given) to below 0.5");
  }
  if (!(stance_slip_m_s >= 0) || !std::isfinite(stance_slip_m_s)) {
    return InvalidArgument("--prior-stance-slip: must be a number >= 0 (0 = off)");
  }
  return Status::Ok();
}

std::string ReconstructionReport::BriefReport() const {
  std::string s = solver + ": " + Count(static_cast<long long>(frames), "frame") +
                  (input_frames > frames ? " (of " + std::to_string(input_frames) + ")" : "") + ", " +
                  std::to_string(windows) + " " + (solver == "ga" ? "planes" : "heading windows") + ", " +
                  std::to_string(observations) + " observations, RMS reprojection " +
                  FormatFixed(rms_reprojection_error_px, 3) + " px, " + std::to_string(outliers) + " outliers, " +
                  std::to_string(filled) + " joint-frames filled\n";
  const std::string unit = metric ? " m" : " (leg length 1)";
  s += "  limbs: thigh " + FormatFixed(thigh_m, 4) + unit + ", shank " + FormatFixed(shank_m, 4) + unit +
       ", pelvis " + FormatFixed(pelvis_width_m, 4) + unit + "; scale from " + scale_source + "; world from " +
       world_source + "\n";
  if (std::abs(floor_rise_m) >= LegReconstructorOptions::kSlopedFloorRiseM) {
    s += "  floor: the floor found " + std::string(floor_rise_m > 0 ? "rises " : "falls ") +
         FormatFixed(100.0 * std::abs(floor_rise_m), 1) +
         " cm over the walk (a ramp or a sloping floor, or the camera's extrinsics tilted)\n";
  }
  s += "  time " + FormatFixed(seconds, 3) + " s (" +
       FormatFixed(seconds > 0 ? static_cast<double>(frames) / seconds : 0.0, 0) + " frames/s); " + message;
  return s;
}

namespace {
// With camera extrinsics the floor is known, and the robust solver's scale
// from the floor under the stance feet puts them on it; a height (Winter's
// ratios, a person's proportions rather than theirs) fixing the lengths
// would instead fix the depth and sink or lift the feet by the height's
// error (7-21 cm on the OpenPose sample). The height is then a prior on the
// scale, weighed with the floor, and compared with what the fit found.
bool HeightIsAScalePrior(const camera::CameraModel& camera, const LegReconstructorOptions& options) {
  return camera.has_extrinsics && options.solver == SolverKind::kRobust && !options.normalise;
}
}  // namespace

StatusOr<SolverInput> PrepareInput(const Tracks2d& tracks, const camera::CameraModel& camera,
                                   const LegReconstructorOptions& options) {
  GAITLIFT_RETURN_IF_ERROR(tracks.Validate());
  GAITLIFT_RETURN_IF_ERROR(camera.Validate());
  SolverInput in;
  in.tracks = &tracks;
  in.camera = camera;
  for (int side = 0; side < 2; ++side) {
    const LegJoints lj = LegOf(static_cast<Side>(side));
    in.legs[side] = tracks.has_joint[JointIndex(lj.hip)] && tracks.has_joint[JointIndex(lj.knee)] &&
                    tracks.has_joint[JointIndex(lj.ankle)];
  }
  if (!in.legs[0] && !in.legs[1]) {
    return InvalidArgument("tracks: need the hip, knee and ankle columns of at least one leg (LHip LKnee LAnkle or "
                           "RHip RKnee RAnkle)");
  }
  auto observed = [&](Joint j) {
    if (!tracks.has_joint[JointIndex(j)]) return false;
    for (const auto& row : tracks.points) {
      if (row[JointIndex(j)].valid()) return true;
    }
    return false;
  };
  const size_t n = tracks.num_frames();
  if (n < 4) return InvalidArgument("tracks: " + Count(static_cast<long long>(n), "frame") + "; at least 4 are needed");
  if (options.solver == SolverKind::kRobust) {
    // The default solver fits a walker: one leg alone leaves its scale and
    // heading free (it converged on millimetre-long thighs), so say so here.
    std::string missing, empty;
    for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kRHip, Joint::kRKnee, Joint::kRAnkle}) {
      if (observed(j)) continue;
      std::string& list = tracks.has_joint[JointIndex(j)] ? empty : missing;
      list += std::string(list.empty() ? "" : " ") + std::string(JointName(j));
    }
    if (!missing.empty()) {
      return InvalidArgument("tracks: no " + missing +
                             " points; the robust solver needs the hip, knee and ankle of both legs (track both legs "
                             "or map them with --joint-map)");
    }
    if (!empty.empty()) {
      // The columns are there: a camera that never sees those joints (the
      // legs below the frame's edge), or a tracker that never found them.
      return InvalidArgument("tracks: " + empty +
                             ": no point in any frame (the joints out of the image throughout, or never found by the "
                             "tracker); the robust solver needs the hip, knee and ankle of both legs seen at least "
                             "once (frame the whole legs, or move the camera back)");
    }
  }
  auto both = [&](Joint l, Joint r) { return (!in.legs[0] || observed(l)) && (!in.legs[1] || observed(r)); };
  in.toe = both(Joint::kLToe, Joint::kRToe);
  in.heel = both(Joint::kLHeel, Joint::kRHeel);
  if (tracks.frames.back() - tracks.frames.front() + 1 != static_cast<long long>(n)) {
    return InvalidArgument("tracks: frame numbers have gaps (frame " + std::to_string(tracks.frames.front()) +
                           " to " + std::to_string(tracks.frames.back()) + " in " + std::to_string(n) +
                           " rows); write a row for every frame, with empty cells where a joint is not seen");
  }
  // Frame rate from the times, else 30 fps.
  std::vector<double> dts;
  for (size_t f = 1; f < n; ++f) {
    if (!std::isnan(tracks.times_s[f]) && !std::isnan(tracks.times_s[f - 1])) {
      dts.push_back(tracks.times_s[f] - tracks.times_s[f - 1]);
    }
  }
  if (!dts.empty()) {
    std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
    in.fps = 1.0 / dts[dts.size() / 2];
  }
  if (!camera.has_extrinsics) {
    // Level camera at the origin: x_cam = x, y_cam = -y, z_cam = -z.
    in.camera.cam_from_world_rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
    in.camera.cam_from_world_translation_m.setZero();
  }
  in.world_from_extrinsics = camera.has_extrinsics;
  if (options.thigh_m) {
    in.thigh_m = *options.thigh_m;
    in.shank_m = *options.shank_m;
  } else if (options.height_m && !HeightIsAScalePrior(camera, options)) {
    in.thigh_m = kThighPerHeight * *options.height_m;
    in.shank_m = kShankPerHeight * *options.height_m;
  } else if (options.height_m) {
    in.height_leg_m = (kThighPerHeight + kShankPerHeight) * *options.height_m;
  }
  in.pixels.resize(n);
  size_t seen = 0;
  for (size_t f = 0; f < n; ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      const Observation2d& o = tracks.points[f][j];
      if (!o.valid()) {
        in.pixels[f][j].setConstant(kNaN);
        continue;
      }
      const Eigen::Vector3d b = camera.CamFromImg(Eigen::Vector2d(o.x_px, o.y_px));
      in.pixels[f][j] = Eigen::Vector2d(camera.fx_px * b.x() / b.z() + camera.cx_px,
                                        camera.fy_px * b.y() / b.z() + camera.cy_px);
      ++seen;
    }
  }
  if (seen == 0) return InvalidArgument("tracks: no joint is observed in any frame");
  return in;
}

StatusOr<JointTrajectories3d> ReconstructLegs(const Tracks2d& tracks, const camera::CameraModel& camera,
                                              const LegReconstructorOptions& options,
                                              ReconstructionReport* report, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  *report = ReconstructionReport();
  GAITLIFT_RETURN_IF_ERROR(options.Validate());
  GAITLIFT_ASSIGN_OR_RETURN(SolverInput in, PrepareInput(tracks, camera, options));
  report->frames = report->input_frames = tracks.num_frames();
  // Frames before the subject is first seen or after it is last seen cannot
  // be recovered (only extrapolated): they are left out, and not solved for.
  // Nor can a second or more out of view (walked out of the image and back):
  // the longest stretch in view is solved, the others left out.
  constexpr double kOutOfViewGapS = 1.0;
  const std::vector<Stretch> in_view = SeenStretches(in.pixels, in.tracks->times_s, kOutOfViewGapS);
  Tracks2d seen_tracks;
  // The robust solver needs each leg's hip, knee and ankle seen somewhere in
  // what it solves: of the stretches, the longest that has them.
  const bool robust = options.solver == SolverKind::kRobust;
  const auto longest_whole = [&](const std::vector<Stretch>& s) {
    size_t best = 0;
    bool best_whole = false;
    for (size_t k = 0; k < s.size(); ++k) {  // Each stretch's joints looked at once; the first of equals kept.
      const bool whole = !robust || UnseenLegJoints(in.pixels, s[k], in.legs).empty();
      if (k == 0 || (whole && !best_whole) ||
          (whole == best_whole && s[k].end - s[k].begin > s[best].end - s[best].begin)) {
        best = k;
        best_whole = whole;
      }
    }
    return s[best];
  };
  const auto whole_note = [](const std::vector<Stretch>& s, Stretch kept) {
    for (const Stretch& o : s) {
      if (o.end - o.begin > kept.end - kept.begin) return std::string(" with each leg's hip, knee and ankle seen");
    }
    return std::string();
  };
  if (!in_view.empty()) {
    const Stretch kept = longest_whole(in_view);
    const auto frame = [&](size_t f) { return std::to_string(tracks.frames[f]); };
    if (in_view.size() > 1) {
      std::string gaps;
      for (size_t k = 1; k < in_view.size(); ++k) {
        gaps += (k > 1 ? ", " : "") + frame(in_view[k - 1].end) + ".." + frame(in_view[k].begin - 1);
      }
      report->warnings.push_back("the subject is out of view (no joint seen for " + FormatFixed(kOutOfViewGapS, 0) +
                                 " s or more) in frames " + gaps + ": solving frames " + frame(kept.begin) + ".." +
                                 frame(kept.end - 1) + ", the longest stretch in view" + whole_note(in_view, kept) +
                                 "; the other frames are left out");
    } else if (kept.begin > 0 || kept.end < in.pixels.size()) {
      report->warnings.push_back("frames " + frame(0) + ".." + frame(in.pixels.size() - 1) +
                                 ": the subject is seen only in frames " + frame(kept.begin) + ".." +
                                 frame(kept.end - 1) + "; the frames outside are left out");
    }
    if (kept.begin > 0 || kept.end < in.pixels.size()) {
      seen_tracks = SliceTracks(tracks, kept.begin, kept.end);
      in.pixels = std::vector(in.pixels.begin() + static_cast<long>(kept.begin),
                              in.pixels.begin() + static_cast<long>(kept.end));
      in.tracks = &seen_tracks;
    }
  }
  // An identity switch (a single-person tracker jumping to someone else):
  // the longest stretch of one person is solved, the others left out.
  const std::vector<Stretch> stretches = SubjectStretches(in.pixels, in.tracks->times_s);
  // Jumping all the time is not one person followed at all (random points,
  // frames out of order): solved as it is, and the gate says so.
  constexpr size_t kMaxSwitches = 3;
  if (stretches.size() > 1 && stretches.size() - 1 <= kMaxSwitches) {
    const Stretch longest = longest_whole(stretches);
    std::string where;
    for (size_t k = 1; k < stretches.size(); ++k) {
      where += (k > 1 ? ", " : "") + std::to_string(in.tracks->frames[stretches[k].begin]);
    }
    report->subject_changes = stretches.size() - 1;
    report->warnings.push_back(
        "the tracked person changes at frame" + std::string(stretches.size() > 2 ? "s " : " ") + where +
        " (the legs jump further than a person moves): solving frames " +
        std::to_string(in.tracks->frames[longest.begin]) + ".." + std::to_string(in.tracks->frames[longest.end - 1]) +
        ", the longest stretch of one person" + whole_note(stretches, longest) + "; the other frames are left out");
    Tracks2d kept = SliceTracks(*in.tracks, longest.begin, longest.end);
    in.pixels = std::vector(in.pixels.begin() + static_cast<long>(longest.begin), in.pixels.begin() + static_cast<long>(longest.end));
    seen_tracks = std::move(kept);
    in.tracks = &seen_tracks;
  }
  if (robust && in.pixels.size() < tracks.num_frames()) {
    const std::string unseen = UnseenLegJoints(in.pixels, {0, in.pixels.size()}, in.legs);
    if (!unseen.empty()) {
      return InvalidArgument("tracks: " + unseen + ": no point in frames " + std::to_string(in.tracks->frames.front()) +
                             ".." + std::to_string(in.tracks->frames.back()) +
                             ", the stretch to solve (the other frames are out of view or another person); the robust "
                             "solver needs the hip, knee and ankle of both legs seen at least once in it (frame the "
                             "whole legs, or move the camera back)");
    }
  }
  // The first and last frames with less than two thirds of the legs in the
  // image (walking into or out of it) help the solve (the hips' path) but
  // are not written: what is outside can only be extrapolated, and came out
  // 0.2-0.9 m wrong (docs/benchmarks.md, "Legs half out of the image at the
  // ends").
  const size_t solved_frames = in.pixels.size();
  const Stretch written = MostlySeenPart(in.pixels, {0, solved_frames}, in.legs);
  const bool ends_left_out = written.begin > 0 || written.end < solved_frames;
  if (ends_left_out) {
    const auto frame = [&](size_t f) { return std::to_string(in.tracks->frames[f]); };
    std::string ends;
    if (written.begin > 0) ends = frame(0) + ".." + frame(written.begin - 1);
    if (written.end < solved_frames) {
      ends += (ends.empty() ? "" : " and ") + frame(written.end) + ".." + frame(solved_frames - 1);
    }
    report->warnings.push_back("in frames " + ends +
                               " less than two thirds of the legs' points are in view (walking into or out of the "
                               "image): solved with the rest but not written, their legs could only be "
                               "extrapolated; writing frames " +
                               frame(written.begin) + ".." + frame(written.end - 1));
  }
  report->frames = in.tracks->num_frames();  // Solved (the written ones: the warning above).
  const bool known = in.thigh_m > 0;
  report->world_source = in.world_from_extrinsics ? "camera extrinsics" : "level camera assumed, floor from the feet";
  report->scale_source = options.thigh_m ? "given limb lengths"
                         : options.height_m && known ? "height (Winter's ratios)"
                         : (in.world_from_extrinsics && !options.normalise) ? "the floor under the stance foot"
                                                                             : "none (normalised, leg length 1)";
  StatusOr<JointTrajectories3d> solved = options.solver == SolverKind::kGa ? SolvePaperGa(in, options, report)
                                                                           : SolveRobust(in, options, report, progress);
  if (!solved.ok()) return solved.status();
  JointTrajectories3d out = std::move(solved).value();
  if (ends_left_out) {
    const auto keep = [&](auto* v) {
      if (v->size() != solved_frames) return;  // Not per frame (an empty optional column).
      *v = std::vector(v->begin() + static_cast<long>(written.begin), v->begin() + static_cast<long>(written.end));
    };
    keep(&out.frames);
    keep(&out.times_s);
    keep(&out.positions);
    keep(&out.quality);
    keep(&out.contact);
    keep(&in.pixels);
  }
  // The gate's measures, in the solver's world (before the floor is placed).
  report->quality = MeasureQuality(out, in.pixels, in.camera, options.noise_px,
                                   std::max(5.0 * options.noise_px, options.robust_loss_px),
                                   report->termination == ReconstructionReport::Termination::kNoConvergence,
                                   options.quality);
  // Ankles out of view in much of the walk: the fit guesses them, and says
  // so (docs/benchmarks.md, "Feet below the image").
  const QualityReport& q = report->quality;
  if (q.frames >= kAnkleWarningMinFrames &&
      static_cast<double>(q.frames_ankle_unseen) >= kAnkleWarningFraction * static_cast<double>(q.frames)) {
    const auto percent = [&](size_t k) { return FormatFixed(100.0 * k / q.frames, 0) + " %"; };
    report->warnings.push_back(
        "an ankle is not seen in " + percent(q.frames_ankle_unseen) + " of the frames written" +
        (q.frames_ankle_outside ? " (the fit puts it outside the image in " + percent(q.frames_ankle_outside) + ")"
                                : "") +
        ": the lower legs there come from the gait's repetition and the priors, not the image, and are often 10 cm "
        "off or more; keep the feet in view (tilt the camera down, or move it back)");
  }
  if (stretches.size() - 1 > kMaxSwitches) {
    report->subject_changes = stretches.size() - 1;
    report->quality.tracks_misfit = true;
    report->quality.failures.push_back("the legs jump further than a person moves " + std::to_string(stretches.size() - 1) +
                                       " times in " + std::to_string(in.pixels.size()) +
                                       " frames: the tracks do not follow one person");
  }
  report->solver = options.solver == SolverKind::kGa ? "ga" : "robust";
  report->metric = known || (in.world_from_extrinsics && !options.normalise && options.solver == SolverKind::kRobust);
  if (options.solver == SolverKind::kGa && !known) {
    report->scale_source = "none (the GA gives shape only; normalised, leg length 1)";
    const double leg_ga = 1.0;
    report->thigh_m = report->thigh_m > 0 ? report->thigh_m : 0.5 * leg_ga;
    report->shank_m = report->shank_m > 0 ? report->shank_m : 0.5 * leg_ga;
  }
  const double leg = report->thigh_m + report->shank_m;
  if (options.height_m && !known && leg > 0) {
    const double floor_height_m = leg / (kThighPerHeight + kShankPerHeight);
    const double ratio = floor_height_m / *options.height_m;
    report->scale_source += " (a walker of " + FormatFixed(floor_height_m, 2) + " m; --height " +
                            FormatFixed(*options.height_m, 2) + ")";
    if (std::abs(ratio - 1.0) > 0.05) {
      report->warnings.push_back(
          "--height " + FormatFixed(*options.height_m, 2) + " m: the floor under the feet makes the walker " +
          FormatFixed(floor_height_m, 2) + " m (" + FormatFixed(std::abs(ratio - 1.0) * 100.0, 0) + " % " +
          (ratio < 1 ? "shorter" : "taller") + "); the scale weighs the height against the floor, which keeps the feet "
          "on it (check the height and the camera's extrinsics; --thigh/--shank fix the lengths instead)");
    }
  }
  if (!in.world_from_extrinsics || report->needs_floor) {
    // The floor under the feet: the lower ankle rests at ankle height.
    std::vector<double> lows;
    for (size_t f = 0; f < out.num_frames(); ++f) {
      double low = INFINITY;
      for (Joint j : {Joint::kLAnkle, Joint::kRAnkle}) {
        if (out.has_joint[JointIndex(j)]) low = std::min(low, out.at(f, j).y());
      }
      if (std::isfinite(low)) lows.push_back(low);
    }
    if (!lows.empty()) {
      std::sort(lows.begin(), lows.end());
      const double floor_y = lows[lows.size() / 20] - kAnkleHeightPerLeg * leg;
      report->camera_height_m = -floor_y;
      for (auto& row : out.positions) {
        for (auto& p : row) p.y() -= floor_y;
      }
      report->warnings.push_back("the camera file has no extrinsics: the camera is taken as level and the floor is "
                                 "placed under the feet (camera " +
                                 FormatFixed(-floor_y, 3) + (report->metric ? " m" : "") + " above it)");
    }
  }
  if (options.normalise && report->metric && leg > 0) {
    for (auto& row : out.positions) {
      for (auto& p : row) p /= leg;
    }
    report->thigh_m /= leg;
    report->shank_m /= leg;
    report->pelvis_width_m /= leg;
    report->metric = false;
    report->scale_source += ", then normalised to leg length 1";
  }
  out.normalised = !report->metric;
  if (!report->metric && !options.normalise) {
    report->warnings.push_back("no limb lengths, height or camera extrinsics: output is in normalised units (leg "
                               "length 1); give --height or --thigh/--shank for metres");
  }
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  GAITLIFT_RETURN_IF_ERROR(out.Validate());
  return out;
}

}  // namespace gaitlift::reconstruct
