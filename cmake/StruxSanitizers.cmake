# Sanitizer builds of strux's own targets (never of dependencies, never via CMAKE_CXX_FLAGS).
#   -DSTRUX_SANITIZE="address;undefined"  ASan + UBSan, float-cast-overflow included; the first
#                                         finding aborts (-fno-sanitize-recover=all)
#   -DSTRUX_SANITIZE=thread               TSan
# scripts/sanitize.sh configures and runs both builds. The libraries strux links (OpenCV, Ceres,
# yaml-cpp) stay uninstrumented: findings inside them are reported only when strux code calls in.
set(STRUX_SANITIZE "" CACHE STRING
    "Sanitizers for strux's own targets: empty, 'address;undefined' or 'thread'")

set(_strux_sanitize_flags "")
if(STRUX_SANITIZE)
  foreach(san IN LISTS STRUX_SANITIZE)
    if(NOT san MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "STRUX_SANITIZE: unknown sanitizer '${san}' (expected address, "
                          "undefined or thread)")
    endif()
  endforeach()
  if("thread" IN_LIST STRUX_SANITIZE AND "address" IN_LIST STRUX_SANITIZE)
    message(FATAL_ERROR "STRUX_SANITIZE: thread and address cannot be combined")
  endif()
  list(JOIN STRUX_SANITIZE "," _strux_sanitizers)
  # -O1 -g1 (after the build type's -O3, so it wins): a quicker build and whole stacks with
  # line numbers in the reports, at a run time that keeps the suite inside the CI budget.
  set(_strux_sanitize_flags -fsanitize=${_strux_sanitizers} -fno-omit-frame-pointer)
  set(_strux_sanitize_compile_flags -O1 -g1)
  if("thread" IN_LIST STRUX_SANITIZE)
    # GCC's maybe-uninitialized analysis misfires on TSan-instrumented -O1 code (std::optional
    # members): the Release build keeps the warning, TSan checks the real thing at run time.
    list(APPEND _strux_sanitize_compile_flags -Wno-maybe-uninitialized)
  endif()
  if("undefined" IN_LIST STRUX_SANITIZE)
    # float-cast-overflow is not part of -fsanitize=undefined: a double -> int cast of an
    # out-of-range value (image sizes, pixel coordinates) is exactly the bug class to catch.
    list(APPEND _strux_sanitize_flags -fsanitize=float-cast-overflow -fno-sanitize-recover=all)
  endif()
  message(STATUS "strux: sanitizers ${_strux_sanitizers} on strux's own targets")
endif()

# Adds the STRUX_SANITIZE flags to `target`'s compile and link lines (no-op when empty).
function(strux_target_sanitizers target)
  if(NOT _strux_sanitize_flags)
    return()
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE ${_strux_sanitize_flags} ${_strux_sanitize_compile_flags})
  # Static libraries pass their link options on to whatever links them (the executables).
  target_link_options(${target} PUBLIC ${_strux_sanitize_flags})
endfunction()
