# strux::io: dataset readers, YAML configs, JSON-lines output. The only layer that touches files
# (with apps/). Sources are globbed because several engineers add readers/writers here.
file(GLOB STRUX_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
strux_add_library(NAME io
  SOURCES ${STRUX_IO_SOURCES}
  PUBLIC_DEPS strux::geometry yaml-cpp nlohmann_json::nlohmann_json
              opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(strux_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
