#pragma once
/// \file planes_bench.hpp
/// `strux-bench planes`: strux's plane estimator against Open3D, PCL and OpenCV rgbd on the same
/// frames in one process, one core: median time per frame and accuracy, as a side-by-side table.

#include <string>
#include <vector>

namespace strux::bench {

/// Options of `strux-bench planes`.
struct PlanesBenchOptions {
  std::string data_dir;  ///< redkitchen-150-199 folder (skipped if absent).
  int repeats = 3;       ///< Timed runs of every method on every frame.
  std::vector<std::string> peers = {"open3d", "pcl", "opencv"};  ///< Peers besides strux.
  std::vector<std::string> methods;  ///< Keep only methods whose name contains one of these
                                     ///< (case-insensitive; empty = all).
  std::vector<double> voxel_sizes_m = {0.02, 0.05};  ///< Voxel sizes of the RANSAC peers.
  int cpu = 0;                  ///< CPU the process is pinned to (-1: no pinning).
  bool synthetic = true;        ///< Run the synthetic part.
  bool real = true;             ///< Run the real-data part.
  std::string csv_path;         ///< Also write the rows as CSV ("" = no).
  std::string json_path;        ///< Also write the rows as JSON ("" = no).
  std::string frames_csv_path;  ///< Also write per-frame floor results (real part) ("" = no).
};

/// Runs the benchmark and prints the Markdown tables to stdout (progress on stderr). Returns the
/// process exit code (0 also when the real data is absent: the synthetic part still runs).
int RunPlanesBench(const PlanesBenchOptions& options);

}  // namespace strux::bench
