if(TARGET strux::eval)
  strux_add_test(NAME eval_tests SOURCES frame_eval_test.cpp floor_eval_test.cpp map_eval_test.cpp
                                         trajectory_eval_test.cpp
                 LIBS strux::eval strux::synth_io strux::io)
endif()
# The charts of strux eval frames --plot (eval_plot.hpp).
if(TARGET strux::eval)
  strux_add_test(NAME eval_plot_tests SOURCES eval_plot_test.cpp LIBS strux::eval strux::io)
endif()
