# strux::onnx: the `onnx` segmentation backend (OpenCV dnn, any ONNX model + MODEL.yaml).
strux_add_library(NAME onnx SOURCES onnx_segmenter.cpp
                  PUBLIC_DEPS strux::semantics
                  PRIVATE_DEPS strux::labels strux::io opencv_core opencv_imgproc opencv_dnn yaml-cpp)
target_include_directories(strux_onnx SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(strux_onnx INTERFACE STRUX_HAS_ONNX_BACKEND)
