# Included from the top-level CMakeLists.txt before any library when STRUX_BUILD_FUZZERS is ON:
# every library of this build is instrumented for libFuzzer coverage and built with ASan and
# UBSan, so the fuzz targets (fuzz/CMakeLists.txt) link against the normal strux::io & co.
# Directory-scoped options, not CMAKE_CXX_FLAGS: they apply to this build tree only.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STRUX_BUILD_FUZZERS needs clang (libFuzzer); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz.sh does)")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
