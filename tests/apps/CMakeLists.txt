# Runs the built `strux` executable as a process on fixture sequences.
if(TARGET strux)
  strux_add_test(NAME apps_tests SOURCES cmd_detect_test.cpp LIBS strux::io)
  add_dependencies(apps_tests strux)
endif()
