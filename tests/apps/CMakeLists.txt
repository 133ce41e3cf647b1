# The apps' shared units (strux::apps) tested directly, on in-memory data (fake_dataset.hpp),
# and the built `strux` executable run as a process on fixture sequences (cmd_detect_test.cpp;
# cmd_map_test.cpp: `strux map` and `strux eval map` on a strux synth sequence it renders;
# cmd_eval_ate_test.cpp: `strux eval ate` on hand-made trajectories; cmd_slam_test.cpp:
# `strux slam` on a rendered walk).
if(TARGET strux)
  set(STRUX_APPS_TEST_SOURCES
      cmd_detect_test.cpp option_parsing_test.cpp config_loading_test.cpp
      segmenter_factory_test.cpp detect_io_test.cpp components_run_test.cpp
      output_staging_test.cpp cmd_outputs_test.cpp)
  # opencv_imgcodecs: the tests read strux's outputs back with cv::imread (strux does not link it).
  set(STRUX_APPS_TEST_LIBS strux::apps strux::io opencv_imgcodecs)
  if(TARGET strux::synth_io)
    list(APPEND STRUX_APPS_TEST_SOURCES cmd_map_test.cpp cmd_eval_ate_test.cpp)
    list(APPEND STRUX_APPS_TEST_LIBS strux::synth_io)
    if(TARGET strux::slam_runtime)
      list(APPEND STRUX_APPS_TEST_SOURCES cmd_slam_test.cpp)  # strux slam, map --poses slam
    endif()
  endif()
  strux_add_test(NAME apps_tests SOURCES ${STRUX_APPS_TEST_SOURCES} LIBS ${STRUX_APPS_TEST_LIBS})
  add_dependencies(apps_tests strux)
  # strux detect --overlay / contact.png / --color --depth, strux eval frames --plot.
  if(TARGET strux::synth_io)
    strux_add_test(NAME apps_picture_tests SOURCES cmd_pictures_test.cpp
                   LIBS strux::apps strux::io strux::synth_io strux::eval opencv_imgcodecs)
    add_dependencies(apps_picture_tests strux)
  endif()
endif()
