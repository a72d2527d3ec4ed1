// Solve options shared by `reconstruct` and `convert`.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/reconstruct/leg_reconstructor.h"

namespace gaitlift::cli {

struct SolveArgs {
  std::string tracks, camera, camera_name;
  std::string solver = "robust";
  std::string minimiser = "own";
  std::string factor_order = "amd";
  double thigh_m = 0, shank_m = 0, height_m = 0;
  bool normalise = false;
  bool quiet = false;
  bool keep_swaps = false;
  bool force = false;           // Write even when the quality gate fails.
  std::string frames;           // "A:B": solve only frames A to B (inclusive).
  std::string image_size;       // "WxH": the image of --camera auto (or of normalised tracks).
  double fov_deg = 0;           // --camera auto: horizontal field of view, if known (0: estimate it).
  std::string video;            // --camera auto: the video the tracks come from (its frame size).
  std::string camera_out;       // --camera auto: where to write the estimated camera ("" = nowhere).
  std::string camera_out_yaml;  // Set by RunSolve: the estimated camera as OpenCV YAML, for camera_out.
  std::string format = "auto", keypoints = "auto", joint_map;
  double fps = 30.0;
  int threads = 0;  // 0: one per core.
  reconstruct::LegReconstructorOptions options;
};

void AddSolveOptions(CLI::App* sub, SolveArgs* args);
// Threads for "0: one per core" (at least 1).
int CoreCount();

// "WxH" in pixels.
StatusOr<std::pair<int, int>> ParseImageSize(const std::string& text);

// The solver options from the arguments (--solver, lengths, threads), validated.
Status PrepareSolveOptions(SolveArgs& args);

// What a solve says besides its joints.
struct SolveOutcome {
  reconstruct::ReconstructionReport report;
  std::string swaps;   // The swap repair's line ("" when none).
  std::string forced;  // The quality gate's failure when --force wrote anyway ("" otherwise).
  std::vector<std::string> warnings;  // About the input (points outside the image).
};

// Tracks for another camera (more than 5 % of the points more than 5 %
// outside its image) are bad input; points a little outside, a warning.
Status CheckTracksInImage(const Tracks2d& tracks, const camera::CameraModel& camera, const std::string& name,
                          std::vector<std::string>* warnings);

// The solve of `convert` and `reconstruct` on tracks already read (`name`
// says whose, in messages): --frames, swap repair, the solve, the quality
// gate (a Status of code kQualityGate unless --force). The Python bindings
// call it too, so that they give the command line's numbers.
StatusOr<JointTrajectories3d> SolveTracks(Tracks2d tracks, const camera::CameraModel& camera, const SolveArgs& args,
                                          const std::string& name, SolveOutcome* outcome,
                                          const reconstruct::ProgressCallback& progress = {});

// Reads tracks and camera, solves, prints the summary; returns the joints.
StatusOr<JointTrajectories3d> RunSolve(SolveArgs& args, std::ostream& out, std::ostream& err,
                                       reconstruct::ReconstructionReport* report);

// The estimated camera's file (--camera-out), when there is one to write.
void AppendCameraOut(const SolveArgs& args, std::vector<PendingFile>* files);

// Frames FIRST:LAST (inclusive frame numbers) of `tracks`.
StatusOr<Tracks2d> SelectFrames(const Tracks2d& tracks, const std::string& range, const std::string& name);

// A camera file (any form camera::ReadCameraFile reads) or 'paper';
// `camera_name` picks one of a file's cameras. `note` (may be null) gets one
// line saying which camera of which form was read, for files that hold
// several or a Z-up world ("" for OpenCV files).
StatusOr<camera::CameraModel> LoadCamera(const std::string& path, const std::string& camera_name = "",
                                         std::string* note = nullptr);
// --camera-name, for the commands that read a camera.
void AddCameraNameOption(CLI::App* sub, std::string* camera_name);

// The tracker-format options (--format, --keypoints, --joint-map, --fps) and the reading.
struct ImportArgs;
void AddImportOptions(CLI::App* sub, std::string* format, std::string* keypoints, std::string* joint_map, double* fps);
StatusOr<Tracks2d> LoadTracks(const std::string& path, const std::string& format, const std::string& keypoints,
                              const std::string& joint_map, double fps, int image_width, int image_height,
                              std::vector<std::string>* warnings, std::string* format_used);

// Left/right swap repair unless `keep`; returns the one-line report ("" when none).
std::string RepairSwaps(Tracks2d* tracks, bool keep);
void AddKeepSwapsFlag(CLI::App* sub, bool* keep);

}  // namespace gaitlift::cli
