strux_add_test(NAME components_tests SOURCES components_test.cpp LIBS strux::components)
