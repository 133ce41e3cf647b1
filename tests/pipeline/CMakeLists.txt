strux_add_test(NAME pipeline_tests SOURCES pipeline_test.cpp LIBS strux::pipeline)
