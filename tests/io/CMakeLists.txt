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
