// libgaitlift_ceres.so: Ceres Solver's minimiser (see ceres_plugin.h).
#include "ceres_plugin.h"

extern "C" __attribute__((visibility("default"))) const gaitlift::cli::CeresApi* gaitlift_ceres_api() {
  static const gaitlift::cli::CeresApi api = [] {
    gaitlift::cli::CeresApi a;
    a.minimiser = gaitlift::reconstruct::CeresMinimiser();
    return a;
  }();
  return &api;
}
