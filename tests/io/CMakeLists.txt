# strux's libraries no longer link OpenCV's imgcodecs (io/pnm_bmp.hpp); the tests do, to check
# strux's decoders and writers against OpenCV's (cv::imencode / cv::imdecode / cv::imread).
find_package(JPEG REQUIRED)
set(STRUX_IO_TEST_CODECS opencv_core opencv_imgproc opencv_imgcodecs)
strux_add_test(NAME io_tests
  SOURCES dataset_test.cpp bad_input_test.cpp config_yaml_test.cpp jsonl_writer_test.cpp
          real_data_test.cpp posed_dataset_test.cpp
  LIBS strux::io strux::detection ${STRUX_IO_TEST_CODECS})
# Scene-graph exports (scene_graph.json, GraphML, PLY) and the viewer in headless Chromium.
strux_add_test(NAME io_scene_graph_tests
  SOURCES scene_graph_io_test.cpp viewer_test.cpp
  LIBS strux::io strux::scene_graph ${STRUX_IO_TEST_CODECS})
# The viewer test checks that the page holds three.js byte for byte.
target_compile_definitions(io_scene_graph_tests PRIVATE
  STRUX_THREE_MIN_JS="${STRUX_THREE_JS_DIR}/three.min.js"
  STRUX_ORBIT_CONTROLS_JS="${STRUX_THREE_JS_DIR}/examples/js/controls/OrbitControls.js")
# The pictures of io/overlay.hpp (strux detect --overlay, contact.png) and the one-frame input
# of io/single_frame.hpp (strux detect --color/--depth).
strux_add_test(NAME io_picture_tests SOURCES overlay_test.cpp single_frame_test.cpp
  LIBS strux::io strux::pipeline ${STRUX_IO_TEST_CODECS})
# Hostile inputs (issue 12): non-regular files, lying headers, odd frames, bad timestamps; the
# PNG, PGM/PPM, BMP and JPEG codecs against OpenCV's (pnm_bmp_test writes a CMYK JPEG itself).
strux_add_test(NAME io_hardening_tests
  SOURCES hardening_test.cpp png_encode_test.cpp pnm_bmp_test.cpp
  LIBS strux::io ${STRUX_IO_TEST_CODECS} JPEG::JPEG)
# The other parsers of outside input (model YAML, components.jsonl, scene descriptions).
set(STRUX_OUTSIDE_PARSER_LIBS strux::io strux::synth_io ${STRUX_IO_TEST_CODECS})
foreach(lib strux::eval strux::onnx)
  if(TARGET ${lib})
    list(APPEND STRUX_OUTSIDE_PARSER_LIBS ${lib})
  endif()
endforeach()
strux_add_test(NAME io_outside_parsers_tests
  SOURCES outside_parsers_test.cpp
  LIBS ${STRUX_OUTSIDE_PARSER_LIBS})
