find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The executable through its file contracts: exit codes, one-line errors,
# no partial outputs. One ctest entry per test method (cli/module.Class.method).
gaitlift_add_python_tests(PREFIX cli PYTHON ${Python3_EXECUTABLE} LABELS cli
  MODULES test_cli test_diff test_tracker_formats test_reliability test_vision test_quality test_cameras
  ENVIRONMENT "GAITLIFT_BIN=$<TARGET_FILE:gaitlift>;GAITLIFT_SHARED_DATA=${GAITLIFT_SHARED_DIR}/data;GAITLIFT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
