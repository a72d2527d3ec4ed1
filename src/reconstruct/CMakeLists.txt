gaitlift_add_library(NAME gaitlift_reconstruct
  SRCS metrics.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::camera
  PRIVATE_LINK_LIBS nlohmann_json::nlohmann_json)
