# Core library: Eigen and the standard library only. No I/O, no logging, no globals.
add_subdirectory(geometry)
add_subdirectory(detection)
add_subdirectory(semantics)
add_subdirectory(components)
# The building map, its rooms and its scene graph (optional while they are being built).
foreach(layer mapping rooms scene_graph)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
add_subdirectory(pipeline)
