# Core library: Eigen and the standard library only. No I/O, no logging, no globals.
add_subdirectory(geometry)
add_subdirectory(detection)
add_subdirectory(semantics)
add_subdirectory(components)
add_subdirectory(pipeline)
