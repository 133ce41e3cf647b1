# strux::slam: RGB-D keyframe SLAM (tracking, local mapping, building-component constraints, loop
# closure). Eigen and Ceres only: features arrive as plain structs (backends/orb extracts them
# with OpenCV), so this layer has no OpenCV, no I/O and no threads (the runtime owns those).
# Sources are globbed because several engineers add factors and stages here.
file(GLOB STRUX_SLAM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
strux_add_library(NAME slam SOURCES ${STRUX_SLAM_SOURCES}
                  PUBLIC_DEPS strux::geometry Ceres::ceres)
