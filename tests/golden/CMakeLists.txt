find_package(Python3 REQUIRED COMPONENTS Interpreter)
# Golden cases: the pipeline's clips against reviewed expected files, by
# `gaitlift diff`. Regenerate only with scripts/update-golden.
foreach(case demo_walk demo_retarget_cmu)
  add_test(NAME golden/${case}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_golden.py $<TARGET_FILE:gaitlift>
            ${CMAKE_CURRENT_SOURCE_DIR}/${case})
  set_tests_properties(golden/${case} PROPERTIES LABELS "golden")
endforeach()
