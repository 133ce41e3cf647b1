strux_add_test(NAME components_tests SOURCES components_test.cpp LIBS strux::components)
strux_add_test(NAME free_top_memory_tests SOURCES free_top_memory_test.cpp LIBS strux::components)
