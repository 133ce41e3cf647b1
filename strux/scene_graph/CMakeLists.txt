# strux::scene_graph: the layered 3D scene graph (keyframes, components, rooms, storeys) built
# from the map's components and layout. Uses strux/mapping/map_types.hpp, which is header-only.
strux_add_library(NAME scene_graph SOURCES scene_graph.cpp PUBLIC_DEPS strux::semantics)
