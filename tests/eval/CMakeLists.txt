if(TARGET strux::eval)
  strux_add_test(NAME eval_tests SOURCES frame_eval_test.cpp floor_eval_test.cpp map_eval_test.cpp
                                         trajectory_eval_test.cpp
                 LIBS strux::eval strux::synth_io strux::io opencv_imgcodecs)
endif()
# The charts of strux eval frames --plot (eval_plot.hpp).
if(TARGET strux::eval)
  # opencv_imgcodecs: the tests decode the charts with cv::imdecode (strux does not link it).
  strux_add_test(NAME eval_plot_tests SOURCES eval_plot_test.cpp
                 LIBS strux::eval strux::io opencv_imgcodecs)
endif()
