// Ceres Solver's minimiser: the robust solver's reference
// (LegReconstructorOptions::ceres_minimiser, `--minimiser ceres`).
//
// It is not in gaitlift_reconstruct: linked in, Ceres's solve brings its
// sparse linear algebra (CHOLMOD, CXSparse, LAPACK, BLAS: a dozen shared
// libraries, ~1-2 ms of every start of a program that has them) to every
// program, though only the comparison with the default minimiser runs it.
// gaitlift_reconstruct_ceres holds it; a program that wants it installs it
// once (the CLI from its plugin libgaitlift_ceres.so, when asked for it).
// A solve that asks for it without fails and says so.
#pragma once

namespace gaitlift::reconstruct {

struct ReferenceMinimiser;  // Opaque: a table the solve calls through.

// From gaitlift_reconstruct_ceres.
const ReferenceMinimiser* CeresMinimiser();

// Installs it for every later solve (any thread); null uninstalls.
void UseReferenceMinimiser(const ReferenceMinimiser* minimiser);
bool HasReferenceMinimiser();

}  // namespace gaitlift::reconstruct
