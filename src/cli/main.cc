#include <iostream>

#include "gaitlift/cli/commands.h"
#include "gaitlift/core/heap.h"

int main(int argc, char** argv) {
  // The solver's buffers of a few MiB per segment and stage: kept in the
  // heap between segments and in huge pages (page faults had cost 6-12 % of
  // a solve on this project's CI machine, and more for one segment).
  gaitlift::ConfigureHeapForSolver();
  return gaitlift::cli::RunCli(argc, argv, std::cout, std::cerr);
}
