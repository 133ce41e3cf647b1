# The apps' shared units (strux::apps) tested directly, on in-memory data (fake_dataset.hpp),
# and the built `strux` executable run as a process on fixture sequences (cmd_detect_test.cpp).
if(TARGET strux)
  strux_add_test(NAME apps_tests
                 SOURCES cmd_detect_test.cpp option_parsing_test.cpp config_loading_test.cpp
                         segmenter_factory_test.cpp detect_io_test.cpp components_run_test.cpp
                 LIBS strux::apps strux::io)
  add_dependencies(apps_tests strux)
endif()
