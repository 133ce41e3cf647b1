if(TARGET strux::onnx)
  strux_add_test(NAME onnx_tests SOURCES onnx_test.cpp LIBS strux::onnx strux::labels)
endif()
