gaitlift_add_library(NAME gaitlift_core
  SRCS status.cc text.cc atomic_file.cc types.cc joints.cc heap.cc
  PUBLIC_LINK_LIBS Eigen3::Eigen)
