# strux::pipeline: PipelineConfig, ProcessFrame, keyframes and the threaded runtime.
strux_add_library(NAME pipeline SOURCES pipeline.cpp runtime.cpp map_observations.cpp building_map.cpp
                  PUBLIC_DEPS strux::components strux::detection strux::mapping strux::rooms
                              strux::scene_graph Threads::Threads)
