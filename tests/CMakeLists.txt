# Tests mirror the source tree: tests/<module>/ for each module.
foreach(module geometry detection semantics components mapping slam rooms scene_graph pipeline io labels onnx eval synth apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
