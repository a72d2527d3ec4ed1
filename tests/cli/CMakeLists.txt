find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The executable through its file contracts: exit codes, one-line errors,
# no partial outputs.
add_test(NAME cli/contracts
  COMMAND ${Python3_EXECUTABLE} -m unittest -v test_cli test_diff test_importers test_reliability test_vision test_quality test_cameras
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(cli/contracts PROPERTIES
  LABELS "cli"
  ENVIRONMENT "GAITLIFT_BIN=$<TARGET_FILE:gaitlift>;GAITLIFT_SHARED_DATA=${GAITLIFT_SHARED_DIR}/data;GAITLIFT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
