# strux::labels: the `labels` segmentation backend and class-map YAML files.
strux_add_library(NAME labels SOURCES labels_segmenter.cpp class_map_yaml.cpp
                  PUBLIC_DEPS strux::semantics
                  PRIVATE_DEPS strux::io opencv_core opencv_imgproc yaml-cpp)
