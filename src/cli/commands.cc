#include "gaitlift/cli/commands.h"

#include <ostream>
#include <string_view>
#include <utility>
#include <vector>

#include "command_registry.h"

namespace gaitlift::cli {
namespace {

constexpr const char* kDescription =
    "gaitlift - 3D leg motion from the 2D tracks of a walking person seen by one calibrated camera,\n"
    "exported as BVH and glTF animation clips.\n"
    "\n"
    "Examples:\n"
    "  gaitlift convert tracks.csv --camera camera.yaml -o walk.bvh -o walk.glb\n"
    "  gaitlift convert openpose_json/ --camera camera.yaml -o walk.glb --height 1.75 --fps 60\n"
    "  gaitlift reconstruct tracks.csv --camera camera.yaml -o joints.csv --thigh 0.44 --shank 0.42\n"
    "  gaitlift synth walk.bvh --camera paper -o tracks.csv --truth truth.csv --noise-px 1\n"
    "  gaitlift eval truth.csv estimate.csv --json\n"
    "  gaitlift calibrate views/*.png --board 9x6 --square 0.025 --floor floor.png -o camera.yaml\n"
    "  gaitlift track walk.avi -o tracks.csv\n"
    "  gaitlift preview joints.csv --camera camera.yaml --tracks tracks.csv --video walk.avi -o preview/\n"
    "  gaitlift diff golden.bvh new.bvh --tol-rot 0.01\n"
    "  gaitlift batch clips.csv -o out/ --jobs 2\n"
    "\n"
    "Exit codes: 0 success; 1 a difference (diff); 2 bad usage or bad input; 3 an internal error or a\n"
    "missing image plugin; 4 the fit is not a walking person (the quality gate of convert and reconstruct:\n"
    "nothing is written; --force writes anyway).\n"
    "Run 'gaitlift COMMAND --help' for a command's options.";

}  // namespace

int RunCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app(kDescription, "gaitlift");
  app.require_subcommand(1);
  app.set_version_flag("--version", "gaitlift 0.1.0");
  // Each command adds its options (some hundred CLI11 objects in all, ~1.5 ms
  // of every run's start): only the one named, when the first argument names
  // one; else all of them (the overview, an unknown command's error).
  using Adder = Command (*)(CLI::App&);
  static constexpr std::pair<const char*, Adder> kCommands[] = {{"convert", AddConvertCommand},
                                                                {"reconstruct", AddReconstructCommand},
                                                                {"retarget", AddRetargetCommand},
                                                                {"diff", AddDiffCommand},
                                                                {"import", AddImportCommand},
                                                                {"track", AddTrackCommand},
                                                                {"calibrate", AddCalibrateCommand},
                                                                {"preview", AddPreviewCommand},
                                                                {"synth", AddSynthCommand},
                                                                {"eval", AddEvalCommand},
                                                                {"render-board", AddRenderBoardCommand},
                                                                {"batch", AddBatchCommand}};
  std::vector<Command> commands;
  const std::string_view first = argc > 1 ? argv[1] : "";
  for (const auto& [name, add] : kCommands) {
    if (first == name) commands.push_back(add(app));
  }
  if (commands.empty()) {
    for (const auto& [name, add] : kCommands) commands.push_back(add(app));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion&) {
    out << "gaitlift 0.1.0\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    if (argc <= 1) msg = "no command given; run 'gaitlift --help' to list the commands";
    err << "error: " << msg << "\n";
    return 2;
  }
  for (const Command& command : commands) {
    if (!command.app->parsed()) continue;
    try {
      StatusOr<int> rc = command.run(out, err);
      if (!rc.ok()) {
        err << "error: " << rc.status().message() << "\n";
        if (rc.status().code() == StatusCode::kQualityGate) return 4;
        return rc.status().code() == StatusCode::kInternal ? 3 : 2;
      }
      return *rc;
    } catch (const std::bad_alloc&) {
      err << "error: out of memory; the input is too large for this machine\n";
      return 2;
    } catch (const std::exception& e) {
      err << "error: internal: " << e.what() << " (please report)\n";
      return 3;
    }
  }
  err << "error: no command given; run 'gaitlift --help'\n";
  return 2;
}

}  // namespace gaitlift::cli
