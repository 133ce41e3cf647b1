#pragma once
/// \file odometry_bench.hpp
/// `strux-bench odometry`: frame-to-frame RGB-D odometry of the peers (OpenCV contrib
/// cv::rgbd::*Odometry, Open3D pipelines::odometry::ComputeRGBDOdometry) on a dataset opened
/// with strux's own reader. Each method's relative motions are chained into camera-to-world
/// poses and written as a TUM trajectory; the table gives failures and CPU time per frame.
/// The peers' headers stay in their own files (bench/odometry_opencv.cpp,
/// bench/odometry_open3d.cpp); this header only sees strux and Eigen types.

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/frame.hpp"

namespace CLI {
class App;
}

namespace strux::bench {

/// Options of `strux-bench odometry`.
struct OdometryBenchOptions {
  std::string dataset;               ///< Dataset spec KIND:DIR, e.g. "7scenes:DIR", "tum:DIR".
  std::string frames;                ///< Half-open frame range "A:B" (B optional); "" = all frames.
  std::vector<std::string> methods;  ///< Method names (OdometryMethod::Name()); empty = all built.
  int cpu = 0;                       ///< CPU the process is pinned to (-1: no pinning).
  double max_depth_m = 4.0;          ///< Depth beyond this is ignored by every method, metres.
  std::string out_dir;               ///< Output folder: OUT/<method>/trajectory.txt, ...
};

/// One frame-to-frame RGB-D odometry method, used as its users would use it: the default
/// parameters of its library, the depth range [0, max depth], identity as the initial guess.
/// Each method keeps the previous frame (converted to its own image types) between calls.
class OdometryMethod {
 public:
  virtual ~OdometryMethod() = default;
  /// Directory-safe identifier, also the --methods name, e.g. "opencv-rgbd".
  virtual std::string Name() const = 0;
  /// Human-readable call, e.g. "cv::rgbd::RgbdOdometry (defaults)".
  virtual std::string Description() const = 0;
  /// Starts a sequence at `frame`: converts it and keeps it as the previous frame (timed).
  virtual void Start(const RgbdFrame& frame) = 0;
  /// Estimates the motion from the previous frame to `frame` (timed: conversion + odometry).
  /// Returns T_previous_current (maps points of `frame`'s camera into the previous camera), or
  /// nullopt when the method reports failure (or the frame lacks what it needs, e.g. colour).
  /// `frame` becomes the previous frame either way.
  virtual std::optional<Eigen::Isometry3d> Track(const RgbdFrame& frame) = 0;
};

using OdometryMethodList = std::vector<std::unique_ptr<OdometryMethod>>;

#ifdef STRUX_BENCH_WITH_OPENCV_RGBD
/// OpenCV contrib cv::rgbd::RgbdOdometry, ICPOdometry and RgbdICPOdometry with their default
/// parameters (pyramids, iterations, depth difference, motion limits) and max depth
/// `max_depth_m`. Limits OpenCV's thread pool to one thread.
OdometryMethodList MakeOpencvOdometryMethods(const PinholeCamera& camera, double max_depth_m);
#endif
#ifdef STRUX_BENCH_WITH_OPEN3D
/// Open3D pipelines::odometry::ComputeRGBDOdometry with the hybrid (photometric + depth) and the
/// colour-only Jacobian, the default OdometryOption with depth_max = `max_depth_m`. Limits
/// Open3D's OpenMP to one thread and its log to errors.
OdometryMethodList MakeOpen3dOdometryMethods(const PinholeCamera& camera, double max_depth_m);
#endif

/// Registers the options of `strux-bench odometry` on `command`, writing into `options`.
void AddOdometryOptions(CLI::App* command, OdometryBenchOptions* options);

/// Runs the benchmark: writes OUT/<method>/trajectory.txt (TUM, camera-to-world, one line per
/// frame, the frame's timestamp) and OUT/<method>/frames.csv (per-frame status and time), prints
/// the Markdown table to stdout (and to OUT/summary.md), progress on stderr. Throws
/// std::invalid_argument naming the option for a bad option, io::InputError for bad input.
/// Returns the process exit code.
int RunOdometryBench(const OdometryBenchOptions& options);

}  // namespace strux::bench
