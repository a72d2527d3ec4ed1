# tests: unit (gtest per module), cli (the executable through its contracts),
# integration (Blender, glTF-Validator, assimp, three.js), golden (the file
# formats), accuracy (the motion: per-case error thresholds).
configure_file(support/test_config.h.in ${CMAKE_CURRENT_BINARY_DIR}/support/test_config.h @ONLY)
add_library(gaitlift_test_support INTERFACE)
target_include_directories(gaitlift_test_support INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/support ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_subdirectory(unit)
add_subdirectory(cli)
add_subdirectory(integration)
add_subdirectory(golden)
add_subdirectory(accuracy)
add_subdirectory(python)
if(GAITLIFT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
