# strux::geometry: core value types (images, cameras, planes, frames, config conventions).
add_library(strux_geometry INTERFACE)
add_library(strux::geometry ALIAS strux_geometry)
target_include_directories(strux_geometry INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(strux_geometry INTERFACE cxx_std_17)
target_link_libraries(strux_geometry INTERFACE Eigen3::Eigen)
