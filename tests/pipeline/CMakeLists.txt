strux_add_test(NAME pipeline_tests SOURCES pipeline_test.cpp LIBS strux::pipeline)
strux_add_test(NAME pipeline_io_tests SOURCES io_test.cpp LIBS strux::pipeline strux::io)
strux_add_test(NAME pipeline_map_observations_tests SOURCES map_observations_test.cpp LIBS strux::pipeline)
strux_add_test(NAME pipeline_building_map_tests SOURCES building_map_test.cpp LIBS strux::pipeline)
