strux_add_test(NAME rooms_tests SOURCES room_detection_test.cpp LIBS strux::rooms)
