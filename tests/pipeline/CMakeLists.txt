strux_add_test(NAME pipeline_tests SOURCES pipeline_test.cpp LIBS strux::pipeline)
strux_add_test(NAME pipeline_io_tests SOURCES io_test.cpp LIBS strux::pipeline strux::io)
