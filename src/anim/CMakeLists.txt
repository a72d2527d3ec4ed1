gaitlift_add_library(NAME gaitlift_anim
  SRCS rotation.cc skeleton.cc
  PUBLIC_LINK_LIBS gaitlift::core Eigen3::Eigen)
