# The strux Python module (STRUX_WITH_PYTHON): strux/__init__.py + strux/_strux.<abi>.so in
# ${CMAKE_BINARY_DIR}/python, so that PYTHONPATH=build/python imports the build tree, and
# `cmake --install` puts the same package into STRUX_PYTHON_INSTALL_DIR.
set(STRUX_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/strux)

pybind11_add_module(strux_python MODULE
  module.cpp arrays.cpp config_binding.cpp results_binding.cpp pipeline_binding.cpp
  dataset_binding.cpp map_binding.cpp)
target_link_libraries(strux_python PRIVATE strux::pipeline strux::io strux::labels)
target_include_directories(strux_python PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(strux_python PRIVATE STRUX_VERSION="${PROJECT_VERSION}")
strux_target_warnings(strux_python)
set_target_properties(strux_python PROPERTIES
  OUTPUT_NAME _strux
  LIBRARY_OUTPUT_DIRECTORY ${STRUX_PYTHON_PACKAGE_DIR})

# The pure-Python part of the package and its type stubs, copied next to the extension.
set(STRUX_PYTHON_FILES __init__.py __init__.pyi _strux.pyi py.typed)
foreach(f ${STRUX_PYTHON_FILES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/strux/${f} ${STRUX_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Debian's python3 looks in /usr/local/lib/python3.X/dist-packages (the default prefix) and in
# /usr/lib/python3.X/dist-packages (--prefix /usr).
set(STRUX_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Where `cmake --install` puts the strux package, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS strux_python LIBRARY DESTINATION ${STRUX_PYTHON_INSTALL_DIR}/strux)
list(TRANSFORM STRUX_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/strux/)
install(FILES ${STRUX_PYTHON_FILES} DESTINATION ${STRUX_PYTHON_INSTALL_DIR}/strux)

# The C++ peer of python/bench_overhead.py (docs/benchmarks.md, "Python overhead").
add_executable(strux-py-overhead-peer overhead_peer.cpp)
target_link_libraries(strux-py-overhead-peer PRIVATE strux::pipeline strux::io)
strux_target_warnings(strux-py-overhead-peer)
