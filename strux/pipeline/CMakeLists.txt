# strux::pipeline: PipelineConfig, ProcessFrame, keyframes and the threaded runtime.
strux_add_library(NAME pipeline SOURCES pipeline.cpp runtime.cpp map_observations.cpp building_map.cpp
                  component_mask.cpp
                  PUBLIC_DEPS strux::components strux::detection strux::mapping strux::rooms
                              strux::scene_graph Threads::Threads)
# strux::slam_runtime: the SLAM system (tracking, the local-mapping thread, building components
# as plane landmarks); only with STRUX_WITH_SLAM.
if(TARGET strux::slam)
  strux_add_library(NAME slam_runtime SOURCES slam_runtime.cpp
                    PUBLIC_DEPS strux::pipeline strux::slam Threads::Threads)
endif()
