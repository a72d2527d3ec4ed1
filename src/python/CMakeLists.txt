# The Python package: build/python/gaitlift/ (import with PYTHONPATH=build/python),
# installed into Debian's python3 by cmake --install. The extension is built
# against Debian's Python (python3-dev), whose ABI any CPython 3.11 shares.
find_program(GAITLIFT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GAITLIFT_SYSTEM_PYTHON)
  message(STATUS "gaitlift: no /usr/bin/python3; Python bindings not built")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${GAITLIFT_SYSTEM_PYTHON})
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "gaitlift: pybind11 or Python's headers missing (scripts/bootstrap installs them); no Python bindings")
  return()
endif()

set(GAITLIFT_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/gaitlift)
# NO_EXTRAS: no link-time optimisation (its serial pass over every library cost the build minutes; the
# bindings only call into the libraries) and no strip.
pybind11_add_module(_gaitlift NO_EXTRAS bindings.cc)
target_include_directories(_gaitlift PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(_gaitlift PRIVATE gaitlift::cli gaitlift::io gaitlift::skeleton_loader gaitlift::camera
                      gaitlift::reconstruct gaitlift::reconstruct_ceres gaitlift::export_diff CLI11::CLI11)
set_target_properties(_gaitlift PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${GAITLIFT_PYTHON_DIR})
gaitlift_target_defaults(_gaitlift)

set(_py_sources __init__.py __init__.pyi dask.py py.typed)
foreach(f ${_py_sources})
  configure_file(gaitlift/${f} ${GAITLIFT_PYTHON_DIR}/${f} COPYONLY)
endforeach()
# Where the command line is, for the batch runners (build tree here; the installed copy gets the installed path).
file(GENERATE OUTPUT ${GAITLIFT_PYTHON_DIR}/_paths.py CONTENT "GAITLIFT_BIN = '$<TARGET_FILE:gaitlift>'\n")

# Debian's python3 reads packages from /usr/lib/python3/dist-packages and,
# under other prefixes (/usr/local), PREFIX/lib/python3.X/dist-packages
# (relative destinations, so that cmake --install --prefix moves them).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(GAITLIFT_PYTHON_SITE lib/python3/dist-packages)
else()
  set(GAITLIFT_PYTHON_SITE lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
install(TARGETS _gaitlift LIBRARY DESTINATION ${GAITLIFT_PYTHON_SITE}/gaitlift)
foreach(f ${_py_sources})
  install(FILES gaitlift/${f} DESTINATION ${GAITLIFT_PYTHON_SITE}/gaitlift)
endforeach()
install(CODE "file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${GAITLIFT_PYTHON_SITE}/gaitlift/_paths.py\" \"GAITLIFT_BIN = '\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/gaitlift'\\n\")")
message(STATUS "gaitlift: Python package in ${GAITLIFT_PYTHON_DIR}, installed to PREFIX/${GAITLIFT_PYTHON_SITE}")
