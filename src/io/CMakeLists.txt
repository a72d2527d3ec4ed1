gaitlift_add_library(NAME gaitlift_io
  SRCS tracks_csv.cc csv_table.cc track_importers.cc skeleton_loader.cc swap_repair.cc bvh_reader.cc bvh_kinematics.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim
  PRIVATE_LINK_LIBS nlohmann_json::nlohmann_json assimp::assimp)
