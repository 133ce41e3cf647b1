# strux::components: geometric-semantic fusion, dangling removal, structural validation.
strux_add_library(NAME components SOURCES fusion.cpp structural_validation.cpp completion.cpp
                  free_top_memory.cpp geometry_labels.cpp floor_tracker.cpp coplanar_merge.cpp
                  gravity.cpp
                  PUBLIC_DEPS strux::semantics)
