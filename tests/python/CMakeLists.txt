# The Python module's tests (pytest, Debian's python3-pytest), one ctest test per test file so
# that `ctest -R Python` selects them. They import the module from the build tree
# (${CMAKE_BINARY_DIR}/python), run build/bin/strux for the CLI comparisons, and read
# STRUX_SHARED_DATA_DIR when it exists (skipping cleanly otherwise).
set(STRUX_PYTHON_TESTS test_config test_arrays test_pipeline test_cli_equal test_gil test_dataset_map
    test_examples test_stubs test_install)
# The CLI comparisons need the strux tool (STRUX_BUILD_APPS); without it they skip.
if(TARGET strux)
  set(STRUX_CLI $<TARGET_FILE:strux>)
else()
  set(STRUX_CLI "")
endif()
foreach(name ${STRUX_PYTHON_TESTS})
  add_test(NAME Python.${name}
           COMMAND ${STRUX_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py)
  set_tests_properties(Python.${name} PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;STRUX_BIN=${STRUX_CLI};STRUX_SHARED_DATA_DIR=${STRUX_SHARED_DATA_DIR};STRUX_SOURCE_DIR=${PROJECT_SOURCE_DIR};STRUX_BINARY_DIR=${CMAKE_BINARY_DIR};MPLBACKEND=Agg")
endforeach()
