cmake_minimum_required(VERSION 3.20)
project(gaitlift VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAITLIFT_BUILD_TESTS "Build unit, CLI and integration tests" ON)
option(GAITLIFT_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
option(GAITLIFT_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(GAITLIFT_BUILD_PYTHON "Build the Python bindings (pybind11)" ON)
set(GAITLIFT_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address;undefined")
option(GAITLIFT_WERROR "Treat warnings as errors" OFF)
option(GAITLIFT_NATIVE "Optimise for this machine's processor (-march=native); OFF for a binary that runs on any x86-64" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/scripts/cmake)
include(GaitliftHelpers)

# The solver's dense kernels (Eigen's products, the normal equations' sums)
# take this processor's vector instructions: AVX2 and FMA here, 9 % off the
# loops' and turns' wall time and 8-10 % off the treadmill's
# (docs/benchmarks.md).
if(GAITLIFT_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native GAITLIFT_HAS_MARCH_NATIVE)
  if(GAITLIFT_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d videoio imgcodecs aruco)
find_package(assimp REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(pugixml REQUIRED)
if(GAITLIFT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# Test data: tests/data (in the repository), and the data that may not be
# copied (Bandai-Namco, SFU) read in place from ../shared beside the checkout
# when it is there; the tests that need it skip without it.
get_filename_component(_gaitlift_shared "${CMAKE_CURRENT_SOURCE_DIR}/../shared" ABSOLUTE)
set(GAITLIFT_SHARED_DIR "${_gaitlift_shared}" CACHE PATH "The shared data beside the checkout (optional)")

add_subdirectory(src/core)
add_subdirectory(src/anim)
add_subdirectory(src/io)
add_subdirectory(src/camera)
add_subdirectory(src/reconstruct)
add_subdirectory(src/retarget)
add_subdirectory(exporters)
add_subdirectory(src/synth)
add_subdirectory(src/vision)
add_subdirectory(src/cli)
if(GAITLIFT_BUILD_PYTHON)
  add_subdirectory(src/python)
endif()

if(GAITLIFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GAITLIFT_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

message(STATUS "gaitlift ${PROJECT_VERSION}: build type ${CMAKE_BUILD_TYPE}, tests ${GAITLIFT_BUILD_TESTS}, "
               "benchmarks ${GAITLIFT_BUILD_BENCHMARKS}, fuzzers ${GAITLIFT_BUILD_FUZZERS}, "
               "sanitize '${GAITLIFT_SANITIZE}', werror ${GAITLIFT_WERROR}, native ${GAITLIFT_NATIVE}")
if(EXISTS "${GAITLIFT_SHARED_DIR}/data")
  message(STATUS "gaitlift: shared data at ${GAITLIFT_SHARED_DIR}")
else()
  message(STATUS "gaitlift: no shared data at ${GAITLIFT_SHARED_DIR}: the tests that need it will skip")
endif()
