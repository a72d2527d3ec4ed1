gaitlift_add_library(NAME gaitlift_cli
  SRCS commands.cc batch_command.cc synth_command.cc eval_command.cc reconstruct_command.cc solve_options.cc convert_command.cc retarget_command.cc export_options.cc diff_command.cc import_command.cc vision_commands.cc plugin_loader.cc
  PUBLIC_LINK_LIBS gaitlift::core
  PRIVATE_LINK_LIBS gaitlift::io gaitlift::anim gaitlift::camera gaitlift::reconstruct gaitlift::synth gaitlift::export_bvh gaitlift::export_gltf gaitlift::export_diff gaitlift::retarget
                    CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# CLI11 2.1 is header-only: every file that adds options compiles its App and
# Option code again (11 s a file here, 20 s under ASan, for 13 files). Built as
# two unity files, one per core, it is compiled twice.
set_target_properties(gaitlift_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)

# A plugin the CLI loads when a command needs it (plugin_loader.cc):
# libgaitlift_NAME.so beside the binary, exporting only its table.
function(gaitlift_add_plugin name library)
  add_library(gaitlift_${name}_plugin MODULE ${name}_plugin.cc)
  target_link_libraries(gaitlift_${name}_plugin PRIVATE ${library})
  set_target_properties(gaitlift_${name}_plugin PROPERTIES OUTPUT_NAME gaitlift_${name} PREFIX lib
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  gaitlift_target_defaults(gaitlift_${name}_plugin)
endfunction()
# The vision commands' types come from the headers; their code (and OpenCV's
# image and video libraries) from the plugin, loaded when one of them runs
# (vision_plugin.h): every other command starts without ~230 shared libraries.
gaitlift_add_plugin(vision gaitlift::vision)
# The same for skeleton files and assimp (skeleton_plugin.h): ~2 ms of every
# command's start.
gaitlift_add_plugin(skeleton gaitlift::skeleton_loader)
# And for Ceres Solver's minimiser, the reference (ceres_plugin.h): CHOLMOD,
# LAPACK, BLAS and theirs.
gaitlift_add_plugin(ceres gaitlift::reconstruct_ceres)

add_executable(gaitlift main.cc)
target_link_libraries(gaitlift PRIVATE gaitlift::cli)
# Only the shared libraries the binary calls into are loaded at its start: Ceres's
# imported target lists CHOLMOD, LAPACK and the rest, which only the plugin needs
# (GCC's link here drops them by default, clang's does not).
target_link_options(gaitlift PRIVATE LINKER:--as-needed)
add_dependencies(gaitlift gaitlift_vision_plugin gaitlift_skeleton_plugin gaitlift_ceres_plugin)
gaitlift_target_defaults(gaitlift)

include(GNUInstallDirs)
install(TARGETS gaitlift RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS gaitlift_vision_plugin gaitlift_skeleton_plugin gaitlift_ceres_plugin LIBRARY DESTINATION lib/gaitlift)
