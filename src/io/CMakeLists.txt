gaitlift_add_library(NAME gaitlift_io
  SRCS tracks_csv.cc csv_table.cc track_importers.cc swap_repair.cc bvh_reader.cc bvh_kinematics.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim
  PRIVATE_LINK_LIBS nlohmann_json::nlohmann_json)
# Skeleton files through assimp: apart, so that only what reads them loads
# assimp (the CLI through a plugin, src/cli/skeleton_plugin.h).
gaitlift_add_library(NAME gaitlift_skeleton_loader
  SRCS skeleton_loader.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim
  PRIVATE_LINK_LIBS assimp::assimp)
