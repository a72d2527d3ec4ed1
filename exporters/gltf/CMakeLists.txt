gaitlift_add_library(NAME gaitlift_export_gltf
  SRCS gltf_model.cc gltf_writer.cc gltf_reader.cc gltf_rig.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim
  PRIVATE_LINK_LIBS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
