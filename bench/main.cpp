/// \file main.cpp
/// strux-bench: benchmarks of strux against its peers. Subcommands `planes`
/// (bench/planes_bench.hpp) and `odometry` (bench/odometry_bench.hpp).

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <sstream>

#include "bench/odometry_bench.hpp"
#include "bench/planes_bench.hpp"

#ifndef STRUX_BENCH_DEFAULT_DATA
#define STRUX_BENCH_DEFAULT_DATA "../shared/data/redkitchen-150-199"
#endif

int main(int argc, char** argv) {
  CLI::App app{"strux-bench: strux against Open3D, PCL and OpenCV rgbd on the same frames"};
  app.require_subcommand(1);
  strux::bench::PlanesBenchOptions opt;
  opt.data_dir = STRUX_BENCH_DEFAULT_DATA;
  std::string peers = "open3d,pcl,opencv";
  std::string part = "all";
  CLI::App* planes = app.add_subcommand(
      "planes", "Plane extraction: median ms per 640x480 frame on one core, and accuracy");
  planes->add_option("--data", opt.data_dir, "7-Scenes redkitchen-150-199 folder")
      ->capture_default_str();
  planes->add_option("--repeats", opt.repeats, "Timed runs per method and frame")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  planes->add_option("--peers", peers, "Comma-separated peers besides strux: open3d,pcl,opencv")
      ->capture_default_str();
  planes
      ->add_option("--voxels", opt.voxel_sizes_m,
                   "Voxel sizes (m) for the Open3D / PCL RANSAC peers")
      ->delimiter(',')
      ->capture_default_str();
  planes
      ->add_option("--methods", opt.methods,
                   "Comma-separated name filters: keep only methods whose name contains one "
                   "(case-insensitive), e.g. organized,RgbdPlane; x strux is relative to the first "
                   "strux method kept")
      ->delimiter(',');
  planes->add_option("--cpu", opt.cpu, "CPU to pin to with sched_setaffinity (-1: no pinning)")
      ->capture_default_str();
  planes->add_option("--part", part, "Which frames: all, real or synthetic")
      ->check(CLI::IsMember({"all", "real", "synthetic"}))
      ->capture_default_str();
  planes->add_option("--csv", opt.csv_path, "Also write the rows to this CSV file");
  planes->add_option("--json", opt.json_path, "Also write the rows to this JSON file");
  planes->add_option("--frames-csv", opt.frames_csv_path,
                     "Also write per-frame floor results of the real frames to this CSV file");
  strux::bench::OdometryBenchOptions odometry_opt;
  CLI::App* odometry = app.add_subcommand(
      "odometry",
      "Frame-to-frame RGB-D odometry of the peers (OpenCV rgbd, Open3D): TUM trajectories, "
      "failures and ms per frame on one core");
  strux::bench::AddOdometryOptions(odometry, &odometry_opt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (odometry->parsed()) {
    try {
      return strux::bench::RunOdometryBench(odometry_opt);
    } catch (const std::exception& e) {
      std::cerr << "strux-bench odometry: " << e.what() << "\n";
      return 1;
    }
  }
  opt.peers.clear();
  std::stringstream ss(peers);
  for (std::string p; std::getline(ss, p, ',');) {
    if (!p.empty()) opt.peers.push_back(p);
  }
  opt.real = part != "synthetic";
  opt.synthetic = part != "real";
  try {
    return strux::bench::RunPlanesBench(opt);
  } catch (const std::exception& e) {
    std::cerr << "strux-bench: " << e.what() << "\n";
    return 1;
  }
}
