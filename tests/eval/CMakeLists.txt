if(TARGET strux::eval)
  strux_add_test(NAME eval_tests SOURCES frame_eval_test.cpp LIBS strux::eval)
endif()
