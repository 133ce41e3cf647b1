# strux::pipeline: PipelineConfig, ProcessFrame, keyframes and the threaded runtime.
strux_add_library(NAME pipeline SOURCES pipeline.cpp runtime.cpp
                  PUBLIC_DEPS strux::components strux::detection Threads::Threads)
