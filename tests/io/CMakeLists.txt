strux_add_test(NAME io_tests
  SOURCES dataset_test.cpp bad_input_test.cpp config_yaml_test.cpp jsonl_writer_test.cpp
          real_data_test.cpp posed_dataset_test.cpp
  LIBS strux::io strux::detection)
# Scene-graph exports (scene_graph.json, GraphML, PLY) and the viewer in headless Chromium.
strux_add_test(NAME io_scene_graph_tests
  SOURCES scene_graph_io_test.cpp viewer_test.cpp
  LIBS strux::io strux::scene_graph)
# The viewer test checks that the page holds three.js byte for byte.
target_compile_definitions(io_scene_graph_tests PRIVATE
  STRUX_THREE_MIN_JS="${STRUX_THREE_JS_DIR}/three.min.js"
  STRUX_ORBIT_CONTROLS_JS="${STRUX_THREE_JS_DIR}/examples/js/controls/OrbitControls.js")
# The pictures of io/overlay.hpp (strux detect --overlay, contact.png) and the one-frame input
# of io/single_frame.hpp (strux detect --color/--depth).
strux_add_test(NAME io_picture_tests SOURCES overlay_test.cpp single_frame_test.cpp
  LIBS strux::io strux::pipeline)
# Hostile inputs (issue 12): non-regular files, lying headers, odd frames, bad timestamps.
strux_add_test(NAME io_hardening_tests
  SOURCES hardening_test.cpp png_encode_test.cpp
  LIBS strux::io)
# The other parsers of outside input (model YAML, components.jsonl, scene descriptions).
set(STRUX_OUTSIDE_PARSER_LIBS strux::io strux::synth_io)
foreach(lib strux::eval strux::onnx)
  if(TARGET ${lib})
    list(APPEND STRUX_OUTSIDE_PARSER_LIBS ${lib})
  endif()
endforeach()
strux_add_test(NAME io_outside_parsers_tests
  SOURCES outside_parsers_test.cpp
  LIBS ${STRUX_OUTSIDE_PARSER_LIBS})
