gaitlift_add_library(NAME gaitlift_camera
  SRCS camera_model.cc camera_file.cc calib_formats.cc
  PUBLIC_LINK_LIBS gaitlift::core Eigen3::Eigen
  PRIVATE_LINK_LIBS yaml nlohmann_json::nlohmann_json pugixml::pugixml)
