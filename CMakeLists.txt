cmake_minimum_required(VERSION 3.22)
project(strux VERSION 0.1.0 LANGUAGES CXX)

# Default to Release only when the user gave no build type; never override a given one.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRUX_BUILD_APPS "Build the strux command-line tool" ON)
option(STRUX_WITH_ONNX "Build the ONNX segmentation backend (OpenCV dnn)" ON)
option(STRUX_WITH_SLAM "Build the RGB-D keyframe SLAM (strux slam; needs Ceres)" ON)
option(STRUX_BUILD_BENCH "Build strux-bench with the Open3D / PCL / OpenCV peers" OFF)
option(BUILD_TESTING "Build the tests" ON)
option(STRUX_BUILD_FUZZERS "Build the libFuzzer targets of fuzz/ (clang; instruments all libraries)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(STRUX_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real RGB-D samples used by tests and benchmarks when present")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(StruxWarnings)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
if(STRUX_WITH_SLAM)
  find_package(Ceres 2 REQUIRED)
endif()

if(STRUX_BUILD_FUZZERS)
  include(fuzz/fuzz_flags.cmake)
endif()

# The core library, in dependency order (each layer only uses the ones above it).
add_subdirectory(strux)

# Edges: I/O, backends, simulator, apps.
# imgcodecs is found for the tests and the bench only (they check strux's outputs with
# cv::imread): no strux library or program links it, as on Debian it loads GDAL and ~140 shared
# objects at start (io/pnm_bmp.hpp). strux's codecs are libpng, libjpeg and io/pnm_bmp.cpp.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_subdirectory(io)
add_subdirectory(backends/labels)
if(STRUX_WITH_SLAM)
  add_subdirectory(backends/orb)
endif()
if(STRUX_WITH_ONNX)
  find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
  add_subdirectory(backends/onnx)
endif()
add_subdirectory(synth)
add_subdirectory(eval)
if(STRUX_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  find_package(fmt REQUIRED)
  add_subdirectory(apps)
endif()
if(STRUX_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The Python module (python/, docs/python.md): on when Debian's python3 and pybind11 are found.
set(STRUX_PYTHON_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH
    "Python interpreter of the module and its tests (Debian's python3, with numpy)")
set(Python3_EXECUTABLE "${STRUX_PYTHON_EXECUTABLE}")
find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(STRUX_PYTHON_DEFAULT ON)
else()
  set(STRUX_PYTHON_DEFAULT OFF)
endif()
option(STRUX_WITH_PYTHON "Build the strux Python module (needs python3-dev and pybind11-dev)"
       ${STRUX_PYTHON_DEFAULT})
if(STRUX_WITH_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "STRUX_WITH_PYTHON is ON but ${STRUX_PYTHON_EXECUTABLE} (with its "
                        "headers) or pybind11 was not found: install python3-dev pybind11-dev "
                        "(scripts/setup.sh does) or pass -DSTRUX_WITH_PYTHON=OFF.")
  endif()
  add_subdirectory(python)
endif()
if(STRUX_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  if(STRUX_WITH_PYTHON)
    add_subdirectory(tests/python)
  endif()
endif()
