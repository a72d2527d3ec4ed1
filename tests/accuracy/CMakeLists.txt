find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The accuracy gate: one ctest entry per case of cases.json (accuracy/NAME),
# failing when the case's error is over its stored threshold; exit 77 (a
# skip) when its clip is absent. Thresholds: scripts/update-accuracy.
set(_cases_file ${CMAKE_CURRENT_SOURCE_DIR}/cases.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_cases_file})
file(READ ${_cases_file} _doc)
string(JSON _n LENGTH "${_doc}" cases)
math(EXPR _last "${_n} - 1")
foreach(i RANGE ${_last})
  string(JSON _name GET "${_doc}" cases ${i} name)
  add_test(NAME accuracy/${_name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_case.py ${_name})
  set_tests_properties(accuracy/${_name} PROPERTIES LABELS "accuracy" SKIP_RETURN_CODE 77 TIMEOUT 600
    ENVIRONMENT "GAITLIFT_BIN=$<TARGET_FILE:gaitlift>;GAITLIFT_SHARED_DATA=${GAITLIFT_SHARED_DIR}/data;GAITLIFT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
