# libFuzzer targets (clang): cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DGAITLIFT_BUILD_FUZZERS=ON
# -DGAITLIFT_SANITIZE="address;undefined"; scripts/fuzz does this and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GAITLIFT_BUILD_FUZZERS needs clang (libFuzzer)")
endif()
# libFuzzer's coverage hooks go into the libraries the parsers live in (and
# what they call), not into the solver, the commands or the tests: in the one
# sanitizer build that serves all three they cost ~12 % of every file's compile.
foreach(lib gaitlift_core gaitlift_anim gaitlift_io gaitlift_camera gaitlift_export_bvh gaitlift_export_gltf)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()
set(_targets tracks_csv joints_csv bvh camera openpose deeplabcut gltf)
foreach(t ${_targets})
  string(TOUPPER ${t} _up)
  add_executable(fuzz_${t} fuzz_targets.cc)
  target_compile_definitions(fuzz_${t} PRIVATE GAITLIFT_FUZZ_${_up})
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE gaitlift::io gaitlift::camera gaitlift::export_bvh gaitlift::export_gltf)
  gaitlift_target_defaults(fuzz_${t})
endforeach()
