# strux::mapping: the persistent building map (observations associated into map components).
strux_add_library(NAME mapping SOURCES association.cpp segments.cpp evidence.cpp
                  component_map.cpp
                  PUBLIC_DEPS strux::semantics)
