# The Python package (bindings), gaitlift batch and the dask runner, run by
# Debian's python3 (numpy, dask.distributed from its packages).
if(NOT TARGET _gaitlift)
  return()
endif()
add_test(NAME python/bindings_batch_dask
  COMMAND ${GAITLIFT_SYSTEM_PYTHON} -m unittest -v test_python
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python/bindings_batch_dask PROPERTIES
  LABELS "python"
  TIMEOUT 900
  ENVIRONMENT "GAITLIFT_BIN=$<TARGET_FILE:gaitlift>;GAITLIFT_PYTHON_DIR=${PROJECT_BINARY_DIR}/python;GAITLIFT_TEST_DATA=${GAITLIFT_SHARED_DIR}/data")
