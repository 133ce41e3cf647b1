# strux::semantics: segmentation interface, class maps, semantic planes (stage 2).
strux_add_library(NAME semantics SOURCES class_map.cpp semantic_planes.cpp
                  PUBLIC_DEPS strux::geometry)
