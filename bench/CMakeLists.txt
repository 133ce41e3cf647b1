# strux-bench: strux's estimator against its peers (added only with -DSTRUX_BUILD_BENCH=ON).
# Every peer is optional: a peer whose package is missing is skipped with a message, and
# strux-bench reports it as skipped at run time. Each peer is its own static library and links
# its package PRIVATE, so PCL / Open3D / opencv2/rgbd headers reach no other target.
# Debian 12 packages: libpcl-dev (PCLConfig.cmake, imported targets pcl_*), libopen3d-dev
# (Open3DConfig.cmake, target Open3D::Open3D), libopencv-contrib-dev (OpenCVConfig, opencv_rgbd).

find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(OpenMP COMPONENTS CXX)

set(strux_bench_defs "")
set(strux_bench_peers "")

# Adds peer library strux_bench_<name> from <source>, linked PRIVATE to the given libraries.
function(strux_bench_peer name source)
  add_library(strux_bench_${name} STATIC ${source})
  target_include_directories(strux_bench_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(strux_bench_${name} PRIVATE strux::geometry ${ARGN})
  strux_target_warnings(strux_bench_${name})
endfunction()

# strux itself (the detection stage may not exist yet while it is being written).
if(TARGET strux::detection)
  strux_bench_peer(strux peer_strux.cpp strux::detection)
  list(APPEND strux_bench_defs STRUX_BENCH_WITH_STRUX)
  list(APPEND strux_bench_peers strux_bench_strux)
else()
  message(STATUS "strux-bench: strux::detection target not found, strux rows disabled")
endif()

# Open3D: PointCloud::SegmentPlane and ComputeRGBDOdometry (OpenMP inside; limited to one thread
# at run time).
find_package(Open3D QUIET)
if(Open3D_FOUND AND TARGET Open3D::Open3D AND OpenMP_CXX_FOUND)
  message(STATUS "strux-bench: Open3D ${Open3D_VERSION} found, Open3D peer enabled")
  strux_bench_peer(open3d peer_open3d.cpp Open3D::Open3D OpenMP::OpenMP_CXX)
  target_sources(strux_bench_open3d PRIVATE odometry_open3d.cpp)  # ComputeRGBDOdometry
  list(APPEND strux_bench_defs STRUX_BENCH_WITH_OPEN3D)
  list(APPEND strux_bench_peers strux_bench_open3d)
else()
  message(STATUS "strux-bench: Open3D (libopen3d-dev) not found, skipping the Open3D peer")
endif()

# PCL: SACSegmentation + ExtractIndices, IntegralImageNormalEstimation +
# OrganizedMultiPlaneSegmentation.
find_package(PCL 1.10 QUIET COMPONENTS common filters features segmentation sample_consensus)
if(PCL_FOUND AND PCL_SEGMENTATION_LIBRARY AND OpenMP_CXX_FOUND)
  message(STATUS "strux-bench: PCL ${PCL_VERSION} found, PCL peers enabled")
  # Link PCL's libraries by path rather than through the imported pcl_* targets: Debian's targets
  # drag in all of VTK 9.1, whose VTK::mpi needs an MPI::MPI_C target that nothing provides
  # (generate step fails), and the peer uses no visualisation.
  set(strux_bench_pcl_libs "")
  foreach(comp COMMON SEARCH KDTREE OCTREE FILTERS FEATURES SEGMENTATION SAMPLE_CONSENSUS)
    if(PCL_${comp}_LIBRARY)
      list(APPEND strux_bench_pcl_libs ${PCL_${comp}_LIBRARY})
    endif()
  endforeach()
  strux_bench_peer(pcl peer_pcl.cpp ${strux_bench_pcl_libs} OpenMP::OpenMP_CXX)
  target_include_directories(strux_bench_pcl SYSTEM PRIVATE ${PCL_COMMON_INCLUDE_DIR})
  list(APPEND strux_bench_defs STRUX_BENCH_WITH_PCL)
  list(APPEND strux_bench_peers strux_bench_pcl)
else()
  message(STATUS "strux-bench: PCL (libpcl-dev) not found, skipping the PCL peers")
endif()

# OpenCV contrib rgbd: cv::rgbd::RgbdPlane, and RgbdOdometry / ICPOdometry / RgbdICPOdometry.
find_package(OpenCV 4 QUIET COMPONENTS rgbd)
if(TARGET opencv_rgbd)
  message(STATUS "strux-bench: opencv_rgbd found, OpenCV RgbdPlane peer enabled")
  strux_bench_peer(opencv peer_opencv.cpp opencv_core opencv_imgproc opencv_rgbd)
  target_sources(strux_bench_opencv PRIVATE odometry_opencv.cpp)  # rgbd::*Odometry
  list(APPEND strux_bench_defs STRUX_BENCH_WITH_OPENCV_RGBD)
  list(APPEND strux_bench_peers strux_bench_opencv)
else()
  message(STATUS "strux-bench: opencv_rgbd (libopencv-contrib-dev) not found, skipping it")
endif()

add_executable(strux-bench main.cpp planes_bench.cpp odometry_bench.cpp)
target_include_directories(strux-bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(strux-bench PRIVATE ${strux_bench_peers} strux::geometry strux::io
                                          opencv_core opencv_imgcodecs CLI11::CLI11
                                          nlohmann_json::nlohmann_json)
target_compile_definitions(strux-bench PRIVATE ${strux_bench_defs}
  STRUX_BENCH_DEFAULT_DATA="${STRUX_SHARED_DATA_DIR}/redkitchen-150-199")
strux_target_warnings(strux-bench)
