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
# The keyframe SLAM: Eigen and Ceres (its optimiser), still no I/O and no OpenCV.
if(STRUX_WITH_SLAM)
  add_subdirectory(slam)
endif()
add_subdirectory(pipeline)
