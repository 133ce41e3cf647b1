strux_add_test(NAME semantics_tests SOURCES semantics_test.cpp LIBS strux::semantics)
