strux_add_test(NAME mapping_segments_tests SOURCES segments_test.cpp LIBS strux::mapping)
strux_add_test(NAME component_map_tests SOURCES component_map_test.cpp LIBS strux::mapping)
