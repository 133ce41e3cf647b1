# Detection tests (analytic rooms + the real redkitchen frames when present).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
strux_add_test(NAME detection_tests SOURCES plane_detector_test.cpp ransac_steps_test.cpp
  organized_steps_test.cpp
  LIBS strux::detection opencv_core opencv_imgcodecs)

# Micro-benchmark of the detector (not a ctest): real redkitchen frames and an analytic room.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(detection_microbench detection_microbench.cpp)
  target_link_libraries(detection_microbench PRIVATE strux::detection benchmark::benchmark
    opencv_core opencv_imgcodecs)
  target_compile_definitions(detection_microbench PRIVATE
    STRUX_SHARED_DATA_DIR="${STRUX_SHARED_DATA_DIR}")
  strux_target_warnings(detection_microbench)
endif()
