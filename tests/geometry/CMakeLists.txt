strux_add_test(NAME geometry_tests SOURCES plane_test.cpp depth_noise_test.cpp random_test.cpp
               plane_refit_test.cpp LIBS strux::geometry)
