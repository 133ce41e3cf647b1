# The strux command-line tool: the only place with argv, files and printing.
# Subcommands live in cmd_<name>.cpp; each registers itself through apps/commands.hpp.
# strux::apps holds what the subcommands share (the --config loader, option parsing, the
# segmenter factory, the runtime's dataset source and writers, the components run); it is
# apps-internal and linked by the tool and by tests/apps.
strux_add_library(NAME apps
                  SOURCES config_loading.cpp option_parsing.cpp segmenter_factory.cpp progress.cpp
                          detect_io.cpp components_run.cpp map_run.cpp output_staging.cpp
                          run_interrupt.cpp
                  PUBLIC_DEPS strux::io strux::pipeline strux::labels CLI11::CLI11
                              Threads::Threads)
if(TARGET strux::onnx)
  target_link_libraries(strux_apps PRIVATE strux::onnx)
endif()
if(TARGET strux::slam_runtime)
  target_sources(strux_apps PRIVATE slam_run.cpp)
  target_link_libraries(strux_apps PUBLIC strux::slam_runtime strux::orb)
endif()
add_executable(strux strux.cpp)
set(STRUX_CMDS detect synth demo eval map)
if(TARGET strux::slam_runtime)
  list(APPEND STRUX_CMDS slam)
endif()
foreach(cmd ${STRUX_CMDS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_${cmd}.cpp)
    target_sources(strux PRIVATE cmd_${cmd}.cpp)
    string(TOUPPER ${cmd} CMD)
    target_compile_definitions(strux PRIVATE STRUX_HAS_CMD_${CMD})
  endif()
endforeach()
# Libraries the subcommands use; each is linked only if its target exists.
foreach(lib strux::io strux::detection strux::pipeline strux::synth strux::synth_io strux::labels strux::onnx strux::eval)
  if(TARGET ${lib})
    target_link_libraries(strux PRIVATE ${lib})
  endif()
endforeach()
target_link_libraries(strux PRIVATE strux::apps CLI11::CLI11 fmt::fmt Threads::Threads)
strux_target_warnings(strux)
