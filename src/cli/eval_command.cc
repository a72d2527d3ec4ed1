// gaitlift eval: joint errors of an estimate against ground truth.
#include <ostream>

#include "command_registry.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/reconstruct/metrics.h"

namespace gaitlift::cli {

Command AddEvalCommand(CLI::App& app) {
  struct Args {
    std::string truth, estimate;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Compare estimated 3D joints with ground truth: MPJPE, root-relative MPJPE and PA-MPJPE in mm.\n"
      "Example: gaitlift eval truth.csv estimate.csv --json");
  sub->add_option("truth", args->truth, "Ground-truth joints CSV")->required();
  sub->add_option("estimate", args->estimate, "Estimated joints CSV")->required();
  sub->add_flag("--json", args->json, "Print JSON instead of a table");
  return {sub, [args](std::ostream& out, std::ostream& err) -> StatusOr<int> {
            std::vector<std::string> warnings;
            GAITLIFT_ASSIGN_OR_RETURN(JointTrajectories3d truth, io::ReadJointsCsv(args->truth, &warnings));
            GAITLIFT_ASSIGN_OR_RETURN(JointTrajectories3d est, io::ReadJointsCsv(args->estimate, &warnings));
            for (const std::string& w : warnings) err << "warning: " << w << "\n";
            GAITLIFT_ASSIGN_OR_RETURN(reconstruct::EvalResult r, reconstruct::Evaluate(truth, est));
            out << (args->json ? reconstruct::FormatEvalJson(r) : reconstruct::FormatEvalTable(r));
            return 0;
          }};
}

}  // namespace gaitlift::cli
