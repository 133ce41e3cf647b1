# strux::eval: frame-level component metrics against strux synth ground truth (Table III), the
# floor accuracy of a run's planes (strux eval floor), and the trajectory error of a SLAM run
# (strux eval ate: trajectory_eval.cpp, whose API takes io::Trajectory, hence strux::io public;
# its top-view plot, trajectory_plot.cpp, draws PNGs with OpenCV's imgproc and encodes them with
# io's libpng writer; so do the charts of eval_plot.cpp, on the same plot_canvas.hpp). eval/floor_reference.hpp is
# header-only (Eigen + strux/geometry) so that the detector tests and the bench can use it
# without linking this library.
if(TARGET strux::synth_io)
  strux_add_library(NAME eval SOURCES frame_eval.cpp synth_eval.cpp floor_eval.cpp map_eval.cpp
                                      trajectory_eval.cpp trajectory_plot.cpp
                                      plot_canvas.cpp eval_plot.cpp
                    PUBLIC_DEPS strux::geometry strux::io
                    PRIVATE_DEPS strux::synth_io strux::pipeline nlohmann_json::nlohmann_json
                                 opencv_core opencv_imgproc)
  target_compile_definitions(strux_eval INTERFACE STRUX_HAS_EVAL)
endif()
