/// \file odometry_bench.cpp
/// `strux-bench odometry`. The dataset is read once, frame by frame, with strux's reader (not
/// timed); every method gets each frame in turn (frame -> method), so load changes hit all
/// methods alike. Times are taken around OdometryMethod::Start / Track: the method's own
/// conversion from the strux frame plus its odometry to the relative motion. The statistics are
/// over the Track calls (one per frame after the first).

#include "bench/odometry_bench.hpp"

#include <sched.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bench/timing.hpp"
#include "io/dataset.hpp"
#include "io/trajectory.hpp"

namespace strux::bench {
namespace {

namespace fs = std::filesystem;

/// Every method strux-bench knows, built or not, in table order.
const std::vector<std::string>& KnownMethods() {
  static const std::vector<std::string> kNames = {"opencv-rgbd", "opencv-icp", "opencv-rgbd-icp",
                                                  "open3d-hybrid", "open3d-color"};
  return kNames;
}

std::string Fmt(double x, int precision) {
  if (!std::isfinite(x)) return "–";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << x;
  return s.str();
}
std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

/// Pins the process to `cpu` (-1: no pinning); returns a description for the table header.
std::string PinToCpu(int cpu) {
  if (cpu < 0) return "not pinned";
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof(set), &set) != 0) {
    throw std::invalid_argument("--cpu " + std::to_string(cpu) + ": cannot pin to this CPU");
  }
  return "pinned to CPU " + std::to_string(cpu);
}

/// The half-open range [first, last) of --frames "A:B", "A:", ":B" (B clipped to `size`); ""
/// selects all frames. Throws std::invalid_argument naming the option.
std::pair<size_t, size_t> FrameRange(const std::string& text, size_t size) {
  if (text.empty()) return {0, size};
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    throw std::invalid_argument("--frames '" + text + "': expected A:B (half-open, B optional)");
  }
  auto parse = [&](const std::string& s, size_t fallback) -> size_t {
    if (s.empty()) return fallback;
    if (!std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
      throw std::invalid_argument("--frames '" + text +
                                  "': expected A:B with non-negative integers");
    }
    return static_cast<size_t>(std::stoull(s));
  };
  const size_t a = parse(text.substr(0, colon), 0);
  const size_t b = std::min(parse(text.substr(colon + 1), size), size);
  if (a + 1 >= b) {
    throw std::invalid_argument("--frames '" + text + "' selects fewer than 2 frames of the " +
                                std::to_string(size) + "-frame sequence");
  }
  return {a, b};
}

/// All methods that were built, for `camera`; `skipped` gets the peers that were not.
OdometryMethodList BuiltMethods([[maybe_unused]] const PinholeCamera& camera,
                                [[maybe_unused]] double max_depth_m,
                                [[maybe_unused]] std::vector<std::string>* skipped) {
  OdometryMethodList all;
  [[maybe_unused]] auto append = [&](OdometryMethodList more) {
    for (auto& m : more) all.push_back(std::move(m));
  };
#ifdef STRUX_BENCH_WITH_OPENCV_RGBD
  append(MakeOpencvOdometryMethods(camera, max_depth_m));
#else
  skipped->push_back("opencv-* (opencv_rgbd not found at configure time)");
#endif
#ifdef STRUX_BENCH_WITH_OPEN3D
  append(MakeOpen3dOdometryMethods(camera, max_depth_m));
#else
  skipped->push_back("open3d-* (Open3D not found at configure time)");
#endif
  return all;
}

/// The methods named in `requested` ("all" or empty: every built method), in table order.
/// Throws std::invalid_argument naming --methods for an unknown or unbuilt method.
OdometryMethodList SelectMethods(OdometryMethodList built,
                                 const std::vector<std::string>& requested) {
  const bool all =
      requested.empty() || std::find(requested.begin(), requested.end(), "all") != requested.end();
  for (const auto& name : requested) {
    if (name == "all") continue;
    const auto& known = KnownMethods();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw std::invalid_argument("--methods: unknown method '" + name + "' (valid: all, " +
                                  Join(known, ", ") + ")");
    }
    const bool is_built =
        std::any_of(built.begin(), built.end(), [&](const auto& m) { return m->Name() == name; });
    if (!is_built) {
      throw std::invalid_argument("--methods: '" + name +
                                  "' was not built (its library was not found when strux-bench "
                                  "was configured)");
    }
  }
  OdometryMethodList kept;
  for (auto& m : built) {
    if (all || std::find(requested.begin(), requested.end(), m->Name()) != requested.end()) {
      kept.push_back(std::move(m));
    }
  }
  if (kept.empty()) throw std::invalid_argument("--methods: no odometry method was built");
  return kept;
}

/// One method's run: its chained poses and per-frame records.
struct MethodRun {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< Latest pose.
  std::vector<io::StampedPose> poses;    ///< One per frame, camera-to-world.
  std::vector<double> cpu_ms, wall_ms;   ///< Per Track call.
  int failures = 0;                      ///< Track calls that returned no motion.
  std::vector<std::string> frame_lines;  ///< frames.csv rows.
};

io::StampedPose Stamped(double timestamp, const Eigen::Isometry3d& T_world_camera) {
  io::StampedPose p;
  p.timestamp = timestamp;
  p.t_world_camera = T_world_camera.translation();
  p.q_world_camera = Eigen::Quaterniond(T_world_camera.rotation()).normalized();
  return p;
}

/// Feeds `frame` to `method` (timed) and appends the chained pose to `run`. A failed step keeps
/// the previous pose (constant position).
void Step(OdometryMethod& method, const RgbdFrame& frame, bool first, MethodRun& run) {
  const double w0 = WallNow(), c0 = CpuNow();
  std::optional<Eigen::Isometry3d> T_previous_current;
  if (first) {
    method.Start(frame);
  } else {
    T_previous_current = method.Track(frame);
  }
  const double c1 = CpuNow(), w1 = WallNow();
  const double cpu_ms = 1e3 * (c1 - c0), wall_ms = 1e3 * (w1 - w0);
  if (!first) {
    run.cpu_ms.push_back(cpu_ms);
    run.wall_ms.push_back(wall_ms);
    if (T_previous_current) {
      run.T_world_camera = run.T_world_camera * *T_previous_current;
    } else {
      ++run.failures;
    }
  }
  run.poses.push_back(Stamped(frame.timestamp, run.T_world_camera));
  std::ostringstream line;
  line << frame.index << "," << std::fixed << std::setprecision(6) << frame.timestamp << ","
       << (first                ? "start"
           : T_previous_current ? "ok"
                                : "failed")
       << "," << std::setprecision(3) << cpu_ms << "," << wall_ms;
  run.frame_lines.push_back(line.str());
}

/// Writes OUT/<method>/trajectory.txt and frames.csv.
void WriteRun(const std::string& out_dir, const OdometryMethod& method, const MethodRun& run) {
  const fs::path dir = fs::path(out_dir) / method.Name();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::InputError(dir.string(), "cannot create folder: " + ec.message());
  io::WriteTumTrajectory((dir / "trajectory.txt").string(), run.poses);
  const std::string csv = (dir / "frames.csv").string();
  std::ofstream out(csv);
  if (!out) throw io::InputError(csv, "cannot write");
  out << "frame,timestamp,status,cpu_ms,wall_ms\n";
  for (const auto& l : run.frame_lines) out << l << "\n";
  if (!out) throw io::InputError(csv, "write failed");
}

/// The Markdown table of all runs.
std::string Table(const io::Dataset& dataset, std::pair<size_t, size_t> range,
                  const std::string& pinning, const OdometryBenchOptions& opt,
                  const OdometryMethodList& methods, const std::vector<MethodRun>& runs,
                  bool has_gt_start) {
  std::ostringstream md;
  md << "## strux-bench odometry\n\n"
     << "Dataset: " << dataset.Describe() << ", frames [" << range.first << ", " << range.second
     << "); CPU: " << CpuModel() << "; " << pinning << "; max depth " << opt.max_depth_m
     << " m; frame-to-frame, identity initial guess; start pose: "
     << (has_gt_start ? "the first frame's ground truth" : "identity")
     << ". ms/frame = process CPU time (wall time alongside) of one step: the method's "
        "conversion of the strux frame and its odometry against the previous frame. A failed "
        "step keeps the previous pose.\n\n"
     << "| method | what runs | frames | failures | CPU ms/frame (median) | CPU ms/frame (mean) "
        "| wall ms/frame (median) |\n"
     << "|---|---|---:|---:|---:|---:|---:|\n";
  for (size_t k = 0; k < methods.size(); ++k) {
    const MethodRun& r = runs[k];
    md << "| " << methods[k]->Name() << " | " << methods[k]->Description() << " | "
       << r.poses.size() << " | " << r.failures << "/" << r.cpu_ms.size() << " | "
       << Fmt(Median(r.cpu_ms), 1) << " | " << Fmt(Mean(r.cpu_ms), 1) << " | "
       << Fmt(Median(r.wall_ms), 1) << " |\n";
  }
  return md.str();
}

}  // namespace

void AddOdometryOptions(CLI::App* cmd, OdometryBenchOptions* opt) {
  cmd->add_option("--dataset", opt->dataset,
                  "Dataset spec KIND:DIR, KIND one of tum, icl, scannet, 7scenes")
      ->required();
  cmd->add_option("--frames", opt->frames, "Half-open frame range A:B (B optional), e.g. 0:100");
  cmd->add_option("--methods", opt->methods,
                  "Comma-separated methods (default all built): " + Join(KnownMethods(), ", "))
      ->delimiter(',');
  cmd->add_option("--cpu", opt->cpu, "CPU to pin to with sched_setaffinity (-1: no pinning)")
      ->capture_default_str();
  cmd->add_option("--max-depth", opt->max_depth_m, "Depth ignored beyond this (m), every method")
      ->capture_default_str();
  cmd->add_option("--out", opt->out_dir, "Output folder: OUT/<method>/trajectory.txt, ...")
      ->required();
}

int RunOdometryBench(const OdometryBenchOptions& opt) {
  if (!(opt.max_depth_m > 0.0)) {
    throw std::invalid_argument("--max-depth " + std::to_string(opt.max_depth_m) +
                                ": must be a positive number of metres");
  }
  const std::string pinning = PinToCpu(opt.cpu);
  io::DatasetOptions dopt;
  dopt.check_depth = false;  // a frame without depth is a peer's failure, not a bench error
  const std::unique_ptr<io::Dataset> dataset = io::OpenDataset(opt.dataset, dopt);
  const auto range = FrameRange(opt.frames, dataset->size());
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) throw io::InputError(opt.out_dir, "--out: cannot create folder: " + ec.message());
  std::vector<std::string> skipped;
  OdometryMethodList methods =
      SelectMethods(BuiltMethods(dataset->Camera(), opt.max_depth_m, &skipped), opt.methods);
  for (const auto& s : skipped) std::cerr << "strux-bench: skipping " << s << "\n";

  std::vector<MethodRun> runs(methods.size());
  bool has_gt_start = false;
  for (size_t i = range.first; i < range.second; ++i) {
    const RgbdFrame frame = dataset->Read(i);
    const bool first = i == range.first;
    if (first && frame.T_world_camera) {
      has_gt_start = true;
      for (auto& r : runs) r.T_world_camera = *frame.T_world_camera;
    }
    std::cerr << "\r[odometry] frame " << i - range.first + 1 << "/" << range.second - range.first
              << "   " << std::flush;
    for (size_t k = 0; k < methods.size(); ++k) Step(*methods[k], frame, first, runs[k]);
  }
  std::cerr << "\n";
  for (size_t k = 0; k < methods.size(); ++k) WriteRun(opt.out_dir, *methods[k], runs[k]);
  const std::string md = Table(*dataset, range, pinning, opt, methods, runs, has_gt_start);
  std::cout << md << std::flush;
  const std::string summary = (fs::path(opt.out_dir) / "summary.md").string();
  std::ofstream out(summary);
  if (!out) throw io::InputError(summary, "cannot write");
  out << md;
  return 0;
}

}  // namespace strux::bench
