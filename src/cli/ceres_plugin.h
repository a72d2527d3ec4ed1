// The reference minimiser, Ceres Solver's (--minimiser ceres;
// reference_minimiser.h), loaded only when a solve asks for it: linked into
// the binary, Ceres's sparse linear algebra (CHOLMOD, LAPACK, BLAS and
// theirs) cost every command a dozen shared libraries at start. It lives in
// libgaitlift_ceres.so, found as the vision plugin is (vision_plugin.h).
#pragma once

#include "gaitlift/core/status.h"
#include "gaitlift/reconstruct/reference_minimiser.h"

namespace gaitlift::cli {

struct CeresApi {
  // Bumped whenever the table or a type it passes changes (LeastSquaresProblem's layout included).
  static constexpr int kVersion = 1;
  int version = kVersion;
  const reconstruct::ReferenceMinimiser* minimiser = nullptr;
};

inline constexpr const char* kCeresApiSymbol = "gaitlift_ceres_api";

// Installs the reference minimiser from the plugin, once, unless the program
// has one already (the Python module links it).
Status InstallReferenceMinimiser();

}  // namespace gaitlift::cli
