// How the commands plug into the CLI11 app: each adds its subcommand and
// returns a runner that is called when that subcommand was chosen.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iosfwd>
#include <memory>

#include "gaitlift/core/status.h"

namespace gaitlift::cli {

// Runs the command; returns its exit code or a Status for bad input.
using Runner = std::function<StatusOr<int>(std::ostream& out, std::ostream& err)>;

struct Command {
  CLI::App* app = nullptr;
  Runner run;
};

Command AddSynthCommand(CLI::App& app);
Command AddEvalCommand(CLI::App& app);
Command AddReconstructCommand(CLI::App& app);
Command AddConvertCommand(CLI::App& app);
Command AddRetargetCommand(CLI::App& app);
Command AddDiffCommand(CLI::App& app);
Command AddImportCommand(CLI::App& app);
Command AddCalibrateCommand(CLI::App& app);
Command AddRenderBoardCommand(CLI::App& app);
Command AddTrackCommand(CLI::App& app);
Command AddPreviewCommand(CLI::App& app);
Command AddBatchCommand(CLI::App& app);
}  // namespace gaitlift::cli
