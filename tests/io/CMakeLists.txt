strux_add_test(NAME io_tests
  SOURCES dataset_test.cpp bad_input_test.cpp config_yaml_test.cpp jsonl_writer_test.cpp
          real_data_test.cpp
  LIBS strux::io strux::detection)
