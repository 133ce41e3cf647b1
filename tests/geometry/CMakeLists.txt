strux_add_test(NAME geometry_tests SOURCES plane_test.cpp depth_noise_test.cpp LIBS strux::geometry)
