# Simulator tests: core (scene, renderer, noise, trajectories, ground truth) and I/O (YAML,
# scene.json, TUM layout read back through strux::io).
strux_add_test(NAME synth_tests
  SOURCES scene_test.cpp render_test.cpp trajectory_test.cpp ground_truth_test.cpp
          depth_bias_test.cpp rich_presets_test.cpp tilt_drift_test.cpp
          slam_presets_test.cpp
  LIBS strux::synth)
if(TARGET strux::io)
  strux_add_test(NAME synth_io_tests SOURCES synth_io_test.cpp drift_io_test.cpp
    LIBS strux::synth_io strux::io)
endif()

# Render-speed benchmark (not a test; run it pinned to one core with taskset -c 0).
add_executable(synth_render_bench render_bench.cpp)
target_link_libraries(synth_render_bench PRIVATE strux::synth)
strux_target_warnings(synth_render_bench)
set_target_properties(synth_render_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
