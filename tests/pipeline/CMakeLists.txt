strux_add_test(NAME pipeline_tests SOURCES pipeline_test.cpp LIBS strux::pipeline)
strux_add_test(NAME pipeline_io_tests SOURCES io_test.cpp LIBS strux::pipeline strux::io)
strux_add_test(NAME pipeline_map_observations_tests SOURCES map_observations_test.cpp LIBS strux::pipeline)
strux_add_test(NAME pipeline_building_map_tests SOURCES building_map_test.cpp LIBS strux::pipeline)
if(TARGET strux::slam_runtime AND TARGET strux::synth_io)
  strux_add_test(NAME pipeline_slam_runtime_tests SOURCES slam_runtime_test.cpp
                 LIBS strux::slam_runtime strux::orb strux::io strux::synth_io)
endif()
