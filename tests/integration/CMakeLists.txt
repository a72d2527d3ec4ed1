find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(BLENDER_EXECUTABLE blender REQUIRED)
find_program(NODE_EXECUTABLE node REQUIRED)
find_program(ASSIMP_EXECUTABLE assimp REQUIRED)
# The real importers judge the files: Blender 3.4 (headless), the Khronos
# glTF-Validator and three.js (Node), assimp. One ctest entry per test method.
gaitlift_add_python_tests(PREFIX integration PYTHON ${Python3_EXECUTABLE} LABELS integration TIMEOUT 1200
  MODULES test_real_importers
  ENVIRONMENT "GAITLIFT_BIN=$<TARGET_FILE:gaitlift>;GAITLIFT_SHARED_DATA=${GAITLIFT_SHARED_DIR}/data;GAITLIFT_SOURCE_DIR=${PROJECT_SOURCE_DIR};BLENDER=${BLENDER_EXECUTABLE};NODE=${NODE_EXECUTABLE};ASSIMP=${ASSIMP_EXECUTABLE}")
