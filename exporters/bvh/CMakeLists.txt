gaitlift_add_library(NAME gaitlift_export_bvh
  SRCS bvh_reader.cc bvh_kinematics.cc
  PUBLIC_LINK_LIBS gaitlift::core Eigen3::Eigen)
