gaitlift_add_library(NAME gaitlift_cli
  SRCS commands.cc synth_command.cc eval_command.cc reconstruct_command.cc solve_options.cc convert_command.cc export_options.cc diff_command.cc import_command.cc vision_commands.cc
  PUBLIC_LINK_LIBS gaitlift::core
  PRIVATE_LINK_LIBS gaitlift::io gaitlift::anim gaitlift::camera gaitlift::reconstruct gaitlift::synth gaitlift::export_bvh gaitlift::export_gltf gaitlift::export_diff gaitlift::retarget gaitlift::vision
                    CLI11::CLI11)
add_executable(gaitlift main.cc)
target_link_libraries(gaitlift PRIVATE gaitlift::cli)
gaitlift_target_defaults(gaitlift)
