strux_add_test(NAME scene_graph_tests SOURCES scene_graph_test.cpp LIBS strux::scene_graph)
