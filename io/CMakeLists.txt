# strux::io: dataset readers, YAML configs, JSON-lines output. The only layer that touches files
# (with apps/). Sources are globbed because several engineers add readers/writers here.
# strux::pipeline is public: the writers and pictures take its FrameResult (overlay.cpp draws
# pipeline::ComponentMask).
file(GLOB STRUX_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# PNG and JPEG are decoded and written with libpng and libjpeg directly, PGM/PPM and BMP by
# pnm_bmp.cpp: no strux library links OpenCV's imgcodecs, which on Debian loads GDAL and ~140
# shared objects at every start (io/image_io.cpp, io/pnm_bmp.hpp).
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
strux_add_library(NAME io
  SOURCES ${STRUX_IO_SOURCES}
  PUBLIC_DEPS strux::geometry strux::scene_graph strux::pipeline yaml-cpp
              nlohmann_json::nlohmann_json
              opencv_core opencv_imgproc
  PRIVATE_DEPS PNG::PNG JPEG::JPEG)
target_include_directories(strux_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# viewer.html inlines three.js (Debian's libjs-three, r111: classic scripts, no modules) and the
# viewer's own template and JavaScript (web/). They are embedded into a generated source at
# build time, so the written page opens offline and the strux binary reads no asset files.
set(STRUX_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH
    "Folder of three.js (three.min.js, examples/js/controls/OrbitControls.js): Debian libjs-three")
set(STRUX_THREE_MIN_JS "${STRUX_THREE_JS_DIR}/three.min.js")
set(STRUX_ORBIT_CONTROLS_JS "${STRUX_THREE_JS_DIR}/examples/js/controls/OrbitControls.js")
foreach(asset STRUX_THREE_MIN_JS STRUX_ORBIT_CONTROLS_JS)
  if(NOT EXISTS "${${asset}}")
    message(FATAL_ERROR "three.js not found: ${${asset}} is missing. Install Debian's libjs-three "
                        "(apt-get install libjs-three; scripts/setup.sh does) or point "
                        "-DSTRUX_THREE_JS_DIR at a folder with three.min.js and "
                        "examples/js/controls/OrbitControls.js (three.js r111 classic scripts).")
  endif()
endforeach()
set(STRUX_WEB_DIR "${PROJECT_SOURCE_DIR}/web")
set(STRUX_VIEWER_ASSETS_CPP "${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_assets.cpp")
add_custom_command(
  OUTPUT "${STRUX_VIEWER_ASSETS_CPP}"
  COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${STRUX_VIEWER_ASSETS_CPP}"
          "-DASSETS=Template=${STRUX_WEB_DIR}/viewer_template.html|ViewerJs=${STRUX_WEB_DIR}/viewer.js|ThreeJs=${STRUX_THREE_MIN_JS}|OrbitControlsJs=${STRUX_ORBIT_CONTROLS_JS}"
          -P "${STRUX_WEB_DIR}/embed_assets.cmake"
  DEPENDS "${STRUX_WEB_DIR}/embed_assets.cmake" "${STRUX_WEB_DIR}/viewer_template.html"
          "${STRUX_WEB_DIR}/viewer.js" "${STRUX_THREE_MIN_JS}" "${STRUX_ORBIT_CONTROLS_JS}"
  COMMENT "Embedding the viewer template, viewer.js and three.js"
  VERBATIM)
target_sources(strux_io PRIVATE "${STRUX_VIEWER_ASSETS_CPP}")
