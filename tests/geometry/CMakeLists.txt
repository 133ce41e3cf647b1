strux_add_test(NAME geometry_tests SOURCES plane_test.cpp LIBS strux::geometry)
