# strux::eval: frame-level component metrics against strux synth ground truth (Table III) and
# the floor accuracy of a run's planes (strux eval floor). eval/floor_reference.hpp is
# header-only (Eigen + strux/geometry) so that the detector tests and the bench can use it
# without linking this library.
if(TARGET strux::synth_io)
  strux_add_library(NAME eval SOURCES frame_eval.cpp synth_eval.cpp floor_eval.cpp map_eval.cpp
                    PUBLIC_DEPS strux::geometry
                    PRIVATE_DEPS strux::synth_io strux::io strux::pipeline
                                 nlohmann_json::nlohmann_json)
  target_compile_definitions(strux_eval INTERFACE STRUX_HAS_EVAL)
endif()
