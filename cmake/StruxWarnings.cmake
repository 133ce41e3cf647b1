include(StruxSanitizers)

# Warnings (and the STRUX_SANITIZE sanitizers, cmake/StruxSanitizers.cmake) for strux's own
# targets only (never for dependencies, never via CMAKE_CXX_FLAGS).
function(strux_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  strux_target_sanitizers(${target})
endfunction()

# strux_add_library(NAME <short> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates strux_<short> with alias strux::<short>, include root at the repo top.
function(strux_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(strux_${ARG_NAME} ${ARG_SOURCES})
  add_library(strux::${ARG_NAME} ALIAS strux_${ARG_NAME})
  target_include_directories(strux_${ARG_NAME} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_compile_features(strux_${ARG_NAME} PUBLIC cxx_std_17)
  target_link_libraries(strux_${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  strux_target_warnings(strux_${ARG_NAME})
endfunction()

# strux_add_test(NAME <name> SOURCES ... LIBS ...): a GoogleTest executable registered with ctest.
function(strux_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
    STRUX_SHARED_DATA_DIR="${STRUX_SHARED_DATA_DIR}"
    STRUX_BINARY_DIR="${CMAKE_BINARY_DIR}"
    STRUX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  strux_target_warnings(${ARG_NAME})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
