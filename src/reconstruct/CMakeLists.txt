gaitlift_add_library(NAME gaitlift_reconstruct
  SRCS metrics.cc quality.cc edge_on_legs.cc self_calibration.cc leg_reconstructor.cc robust_solver.cc robust_segments.cc least_squares.cc sparse_cholesky.cc paper_ga.cc ga_sequence.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::camera
  PRIVATE_LINK_LIBS nlohmann_json::nlohmann_json Ceres::ceres amd camd)
# What runs Ceres Solver's solve (reference_minimiser.h): the reference
# minimiser and the paper's maximum-likelihood chain fit, for the programs
# that ask for them (the CLI's plugin, the Python module, tests, benches).
gaitlift_add_library(NAME gaitlift_reconstruct_ceres
  SRCS least_squares_ceres.cc chain_ml.cc
  PUBLIC_LINK_LIBS gaitlift::reconstruct
  PRIVATE_LINK_LIBS Ceres::ceres)
