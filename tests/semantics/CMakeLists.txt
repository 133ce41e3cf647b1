strux_add_test(NAME semantics_tests SOURCES semantics_test.cpp semantic_planes_steps_test.cpp
               LIBS strux::semantics)
