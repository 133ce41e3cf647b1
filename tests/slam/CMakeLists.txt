# One test executable per source file of strux/slam (globbed: *_test.cpp).
file(GLOB STRUX_SLAM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${STRUX_SLAM_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  strux_add_test(NAME slam_${test_name} SOURCES ${test_source} LIBS strux::slam)
endforeach()
