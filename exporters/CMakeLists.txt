add_subdirectory(bvh)
add_subdirectory(gltf)
