# The Python package (bindings), gaitlift batch and the dask runner, run by
# Debian's python3 (numpy, dask.distributed from its packages). One ctest
# entry per test method.
if(NOT TARGET _gaitlift)
  return()
endif()
gaitlift_add_python_tests(PREFIX python PYTHON ${GAITLIFT_SYSTEM_PYTHON} LABELS python TIMEOUT 900
  MODULES test_python
  ENVIRONMENT "GAITLIFT_BIN=$<TARGET_FILE:gaitlift>;GAITLIFT_PYTHON_DIR=${PROJECT_BINARY_DIR}/python;GAITLIFT_SHARED_DATA=${GAITLIFT_SHARED_DIR}/data;GAITLIFT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
