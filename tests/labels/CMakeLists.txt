strux_add_test(NAME labels_tests SOURCES labels_test.cpp
               LIBS strux::labels opencv_core opencv_imgcodecs)
