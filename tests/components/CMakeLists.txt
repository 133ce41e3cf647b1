strux_add_test(NAME components_tests SOURCES components_test.cpp LIBS strux::components)
strux_add_test(NAME free_top_memory_tests SOURCES free_top_memory_test.cpp LIBS strux::components)
strux_add_test(NAME gravity_tests SOURCES gravity_test.cpp LIBS strux::components)
strux_add_test(NAME floor_tracker_tests SOURCES floor_tracker_test.cpp LIBS strux::components)
