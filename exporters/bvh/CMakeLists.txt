gaitlift_add_library(NAME gaitlift_export_bvh
  SRCS bvh_writer.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim Eigen3::Eigen)
