// Solve options shared by `reconstruct` and `convert`.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/reconstruct/leg_reconstructor.h"

namespace gaitlift::cli {

struct SolveArgs {
  std::string tracks, camera;
  std::string solver = "robust";
  double thigh_m = 0, shank_m = 0, height_m = 0;
  bool normalise = false;
  bool quiet = false;
  reconstruct::LegReconstructorOptions options;
};

void AddSolveOptions(CLI::App* sub, SolveArgs* args);

// Reads tracks and camera, solves, prints the summary; returns the joints.
StatusOr<JointTrajectories3d> RunSolve(SolveArgs& args, std::ostream& out, std::ostream& err,
                                       reconstruct::ReconstructionReport* report);

StatusOr<camera::CameraModel> LoadCamera(const std::string& path);

}  // namespace gaitlift::cli
