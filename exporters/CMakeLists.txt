add_subdirectory(bvh)
add_subdirectory(gltf)
gaitlift_add_library(NAME gaitlift_export_diff
  SRCS clip_diff.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim gaitlift::io gaitlift::export_bvh gaitlift::export_gltf
  PRIVATE_LINK_LIBS nlohmann_json::nlohmann_json)
