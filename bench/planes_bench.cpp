/// \file planes_bench.cpp
/// `strux-bench planes`. Every method runs on the same frames in this process; the runs are
/// interleaved (repeat -> frame -> method) so that machine noise hits all methods alike. Times are
/// taken around PlaneMethod::Run (raw depth image -> final planes, the method's own point-cloud
/// conversion included); accuracy comes from the first repeat.

#include "bench/planes_bench.hpp"

#include <sched.h>
#include <time.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/method.hpp"
#include "bench/timing.hpp"
#include "tests/common/analytic_scene.hpp"
#include "tests/common/redkitchen.hpp"

namespace strux::bench {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Synthetic matching: a detected plane counts for a ground-truth plane within these.
constexpr double kMatchAngleDeg = 10.0;
constexpr double kMatchOffsetM = 0.10;
// A ground-truth plane counts as present in a synthetic frame with this many pixels.
constexpr size_t kMinVisiblePixels = 3000;
// "Lowest horizontal plane": world normal within this of up, and at least this area.
constexpr double kHorizontalTolDeg = 10.0;
constexpr double kMinHorizontalAreaM2 = 0.10;

/// Valid pixels of `frame` within 3 cm of `floor_world` (the reference floor's visible area).
size_t FloorPixels(const RgbdFrame& frame, const Plane& floor_world) {
  const Plane floor_cam = floor_world.Transformed(frame.T_world_camera->inverse());
  size_t n = 0;
  for (int v = 0; v < frame.depth.height(); ++v) {
    for (int u = 0; u < frame.depth.width(); ++u) {
      const float z = frame.depth.MetresAt(static_cast<size_t>(v) * frame.depth.width() + u);
      if (z > 0.0f &&
          std::abs(floor_cam.SignedDistance(frame.camera.Backproject(u, v, z))) < 0.03) {
        ++n;
      }
    }
  }
  return n;
}

double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return std::nan("");
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::string Fmt(double x, int precision) {
  if (!std::isfinite(x)) return "–";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << x;
  return s.str();
}

/// A ground-truth plane visible in a synthetic frame.
struct GroundTruthPlane {
  std::string kind;  ///< "floor" or "wall".
  Plane plane_cam;   ///< Canonical camera-frame plane.
};

/// One frame as every method sees it.
struct BenchFrame {
  DepthImage depth;
  PinholeCamera camera;
  std::vector<GroundTruthPlane> truth;  ///< Synthetic frames only.
};

/// Synthetic frames: a 5 x 4 x 2.7 m box room with a 0.75 m table, seen from several poses,
/// rendered with Kinect axial noise (tests/common/analytic_scene.hpp).
std::vector<BenchFrame> SyntheticFrames() {
  using V = Eigen::Vector3d;
  testing::Scene scene = testing::BoxRoom(5.0, 4.0, 2.7);
  testing::AddBox(scene, V(2.2, 1.6, 0.0), V(3.2, 2.4, 0.75), 7);
  const std::vector<std::pair<V, V>> poses = {
      {V(0.8, 0.8, 1.4), V(3.5, 2.5, 0.6)}, {V(4.2, 0.7, 1.5), V(1.5, 3.0, 0.5)},
      {V(2.5, 3.5, 1.2), V(2.5, 0.5, 0.6)}, {V(0.7, 3.3, 1.6), V(4.0, 0.8, 0.3)},
      {V(4.3, 3.3, 1.3), V(1.0, 1.0, 1.0)}, {V(2.5, 0.4, 1.0), V(2.7, 3.5, 0.9)},
      {V(0.6, 2.0, 1.5), V(4.5, 2.2, 0.2)}, {V(4.4, 2.0, 1.1), V(0.3, 1.5, 1.2)}};
  const PinholeCamera cam;  // 640 x 480, f = 525
  std::vector<BenchFrame> frames;
  uint32_t seed = 1;
  for (const auto& [eye, target] : poses) {
    const Eigen::Isometry3d T_world_camera = testing::LookAt(eye, target);
    testing::Rendered r = testing::Render(scene, cam, T_world_camera, true, seed++);
    BenchFrame f;
    f.depth = std::move(r.depth);
    f.camera = cam;
    std::vector<size_t> count(scene.rects.size(), 0);
    for (int i : r.rect_index) {
      if (i >= 0) ++count[static_cast<size_t>(i)];
    }
    const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
    for (size_t i = 0; i < scene.rects.size(); ++i) {
      const int label = scene.rects[i].label;
      if ((label != 1 && label != 2) || count[i] < kMinVisiblePixels) continue;
      f.truth.push_back(
          {label == 2 ? "floor" : "wall", scene.rects[i]
                                              .PlaneWorld()
                                              .Transformed(T_camera_world)
                                              .OrientedToward(Eigen::Vector3d::Zero())});
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

/// Per-method accumulators.
struct MethodStats {
  std::vector<double> wall_ms, cpu_ms;
  double planes = 0.0;
  double input_points = 0.0;  // summed over the scored frames
  int frames = 0;
  // Synthetic: per kind, found / total and errors of the found ones.
  std::map<std::string, int> found, total;
  std::map<std::string, std::vector<double>> angle_err_deg, offset_err_cm;
  // Real: true-floor counts and the found floor's geometry.
  int floor_any = 0, floor_lowest = 0;
  std::vector<double> floor_gravity_deg, floor_offset_m, floor_ref_deg;
  std::vector<std::string> frame_lines;  // per-frame CSV lines (real part) for --frames-csv
};

/// Times `m` on `frame` (one run) and adds the sample.
void TimeRun(PlaneMethod& m, const BenchFrame& frame, MethodStats& s) {
  const double w0 = WallNow(), c0 = CpuNow();
  m.Run(frame.depth, frame.camera);
  const double c1 = CpuNow(), w1 = WallNow();
  s.wall_ms.push_back(1e3 * (w1 - w0));
  s.cpu_ms.push_back(1e3 * (c1 - c0));
}

/// Best detected plane for a ground-truth plane: (angle deg, |delta d| m), or nullopt.
std::optional<std::pair<double, double>> BestMatch(const std::vector<DetectedPlane>& planes,
                                                   const Plane& truth_cam) {
  std::optional<std::pair<double, double>> best;
  double best_score = 1e18;
  for (const auto& p : planes) {
    const Plane q = p.plane_cam.OrientedToward(Eigen::Vector3d::Zero());
    const double a = q.AngleDeg(truth_cam), dd = std::abs(q.d - truth_cam.d);
    if (a > kMatchAngleDeg || dd > kMatchOffsetM) continue;
    const double score = a + 100.0 * dd;  // 1 deg ~ 1 cm
    if (score < best_score) {
      best_score = score;
      best = std::make_pair(a, dd);
    }
  }
  return best;
}

/// World plane with its normal turned toward `up`.
Plane WorldUp(const Plane& plane_cam, const Eigen::Isometry3d& T_world_camera,
              const Eigen::Vector3d& up) {
  Plane w = plane_cam.Transformed(T_world_camera);
  if (w.normal.dot(up) < 0) w = {-w.normal, -w.d};
  return w;
}

void ScoreReal(const MethodOutput& out, const RgbdFrame& frame, const Plane& floor_world,
               const Eigen::Vector3d& up, MethodStats& s) {
  const Eigen::Isometry3d& T = *frame.T_world_camera;
  // (1) Any plane of the set is the real floor (FloorFound, 2 deg / 3 cm); keep the best one.
  const DetectedPlane* best = nullptr;
  double best_angle = 1e9;
  const Plane floor_cam = floor_world.Transformed(T.inverse()).OrientedToward({0, 0, 0});
  for (const auto& p : out.planes) {
    if (!testing::FloorFound({p}, frame, floor_world)) continue;
    const double a = p.plane_cam.AngleDeg(floor_cam);
    if (a < best_angle) {
      best_angle = a;
      best = &p;
    }
  }
  if (best != nullptr) {
    ++s.floor_any;
    const Plane w = WorldUp(best->plane_cam, T, up);
    s.floor_gravity_deg.push_back(std::acos(std::clamp(w.normal.dot(up), -1.0, 1.0)) / kDeg);
    s.floor_offset_m.push_back(w.d);
    s.floor_ref_deg.push_back(best_angle);
  }
  // (2) The lowest horizontal plane (world normal within 10 deg of up, area >= 0.10 m^2; the
  // area is the inliers' extent, computed the same way for every method).
  const DetectedPlane* lowest = nullptr;
  double lowest_h = 1e18;
  for (const auto& p : out.planes) {
    // The camera-facing normal must point up: a floor is seen from above (this rejects the
    // undersides of tables and spurious planes seen from below).
    const Plane w = p.plane_cam.OrientedToward(Eigen::Vector3d::Zero()).Transformed(T);
    if (w.normal.dot(up) < std::cos(kHorizontalTolDeg * kDeg)) continue;
    if (p.extent_m.x() * p.extent_m.y() < kMinHorizontalAreaM2) continue;
    const double h = up.dot(T * p.centroid_cam);
    if (h < lowest_h) {
      lowest_h = h;
      lowest = &p;
    }
  }
  const bool lowest_ok = lowest != nullptr && testing::FloorFound({*lowest}, frame, floor_world);
  if (lowest_ok) ++s.floor_lowest;
  // Per-frame record: the best floor match and the lowest horizontal plane vs the reference.
  std::ostringstream line;
  line << frame.depth_name << "," << out.planes.size() << "," << (best != nullptr) << ",";
  if (best != nullptr) {
    line << best->plane_cam.AngleDeg(floor_cam) << "," << 100.0 * (best->plane_cam.d - floor_cam.d);
  } else {
    line << ",";
  }
  line << "," << lowest_ok << ",";
  if (lowest != nullptr) {
    line << lowest->plane_cam.AngleDeg(floor_cam) << ","
         << 100.0 * (lowest->plane_cam.d - floor_cam.d) << "," << lowest_h;
  } else {
    line << ",,";
  }
  s.frame_lines.push_back(line.str());
}

void ScoreSynthetic(const MethodOutput& out, const BenchFrame& frame, MethodStats& s) {
  for (const auto& gt : frame.truth) {
    ++s.total[gt.kind];
    const auto m = BestMatch(out.planes, gt.plane_cam);
    if (!m) continue;
    ++s.found[gt.kind];
    s.angle_err_deg[gt.kind].push_back(m->first);
    s.offset_err_cm[gt.kind].push_back(100.0 * m->second);
  }
}

/// Runs all methods over `frames`: one warm-up run each, then `repeats` interleaved passes.
/// `score(output, frame index, stats)` is called for the first pass. Methods slower than
/// kSlowMs (median of the first pass) are not repeated: one sample per frame is plenty for them
/// and repeating them would take minutes.
constexpr double kSlowMs = 100.0;
template <class Score>
std::vector<MethodStats> RunAll(MethodList& methods, const std::vector<BenchFrame>& frames,
                                int repeats, const std::string& part, Score score) {
  std::vector<MethodStats> stats(methods.size());
  std::vector<std::vector<double>> first_pass(methods.size());
  for (auto& m : methods) m->Run(frames.front().depth, frames.front().camera);  // warm-up
  for (int r = 0; r < repeats; ++r) {
    for (size_t f = 0; f < frames.size(); ++f) {
      std::cerr << "\r[" << part << "] repeat " << r + 1 << "/" << repeats << ", frame " << f + 1
                << "/" << frames.size() << "   " << std::flush;
      for (size_t k = 0; k < methods.size(); ++k) {
        if (r > 0 && Median(first_pass[k]) > kSlowMs) continue;
        TimeRun(*methods[k], frames[f], stats[k]);
        if (r == 0) {
          const MethodOutput out = methods[k]->Collect();
          stats[k].planes += static_cast<double>(out.planes.size());
          stats[k].input_points += static_cast<double>(out.input_points);
          ++stats[k].frames;
          score(out, f, stats[k]);
        }
      }
    }
    if (r == 0) {
      for (size_t k = 0; k < methods.size(); ++k) first_pass[k] = stats[k].cpu_ms;
    }
  }
  std::cerr << "\n";
  return stats;
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

/// One output row (both parts), kept for CSV / JSON.
struct Row {
  std::string part, method;
  std::map<std::string, double> values;
};

std::string Ratio(double ms, double ref_ms) {
  if (!std::isfinite(ref_ms) || ref_ms <= 0) return "–";
  return Fmt(ms / ref_ms, ms / ref_ms < 10 ? 2 : 0) + "x";
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

/// Median CPU time of strux's default estimator (the first strux method), NaN when it did not run.
double ReferenceMs(const MethodList& methods, const std::vector<MethodStats>& stats) {
  for (size_t k = 0; k < methods.size(); ++k) {
    if (methods[k]->Family() == "strux") return Median(stats[k].cpu_ms);
  }
  return std::nan("");
}

void WriteCsv(const std::string& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write CSV");
  // Union of the columns, in first-seen order per part.
  std::vector<std::string> cols;
  for (const auto& r : rows) {
    for (const auto& [k, v] : r.values) {
      (void)v;
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
    }
  }
  out << "part,method";
  for (const auto& c : cols) out << "," << c;
  out << "\n";
  for (const auto& r : rows) {
    out << r.part << ",\"" << r.method << "\"";
    for (const auto& c : cols) {
      const auto it = r.values.find(c);
      out << ",";
      if (it != r.values.end() && std::isfinite(it->second)) out << it->second;
    }
    out << "\n";
  }
}

void WriteJson(const std::string& path, const std::vector<Row>& rows, const std::string& cpu,
               const std::string& pinning, int repeats) {
  nlohmann::json j;
  j["cpu"] = cpu;
  j["pinning"] = pinning;
  j["repeats"] = repeats;
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json row;
    row["part"] = r.part;
    row["method"] = r.method;
    for (const auto& [k, v] : r.values) {
      if (std::isfinite(v)) {
        row[k] = v;
      } else {
        row[k] = nullptr;
      }
    }
    j["rows"].push_back(row);
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write JSON");
  out << j.dump(2) << "\n";
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

/// The methods whose name contains one of `filters` (case-insensitive), in their order. Throws
/// std::invalid_argument naming a filter that matches no method.
MethodList FilterMethods(MethodList all, const std::vector<std::string>& filters) {
  std::vector<bool> used(filters.size(), false);
  MethodList kept;
  for (auto& m : all) {
    bool keep = false;
    for (size_t i = 0; i < filters.size(); ++i) {
      if (Lower(m->Name()).find(Lower(filters[i])) != std::string::npos) keep = used[i] = true;
    }
    if (keep) kept.push_back(std::move(m));
  }
  for (size_t i = 0; i < filters.size(); ++i) {
    if (!used[i]) throw std::invalid_argument("--methods: '" + filters[i] + "' matches no method");
  }
  return kept;
}

}  // namespace

int RunPlanesBench(const PlanesBenchOptions& opt) {
  if (opt.repeats < 1) throw std::invalid_argument("--repeats must be >= 1");
  // One core: pin this thread (all methods run on it; their libraries are limited to one thread
  // by the factories below).
  std::string pinning = "not pinned";
  if (opt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(opt.cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) {
      throw std::runtime_error("sched_setaffinity: cannot pin to CPU " + std::to_string(opt.cpu));
    }
    pinning = "pinned to CPU " + std::to_string(opt.cpu);
  }

  MethodList methods;
  std::vector<std::string> skipped;
  auto wants = [&](const std::string& peer) {
    return std::find(opt.peers.begin(), opt.peers.end(), peer) != opt.peers.end();
  };
  auto append = [&](MethodList more) {
    for (auto& m : more) methods.push_back(std::move(m));
  };
  for (const auto& peer : opt.peers) {
    if (peer != "open3d" && peer != "pcl" && peer != "opencv") {
      throw std::invalid_argument("--peers: unknown peer '" + peer +
                                  "' (valid: open3d, pcl, opencv)");
    }
  }
#ifdef STRUX_BENCH_WITH_STRUX
  append(MakeStruxMethods());
#else
  skipped.push_back("strux (strux::detection was not built)");
#endif
#ifdef STRUX_BENCH_WITH_OPEN3D
  if (wants("open3d")) append(MakeOpen3dMethods(opt.voxel_sizes_m));
#else
  if (wants("open3d")) skipped.push_back("open3d (Open3D not found at configure time)");
#endif
#ifdef STRUX_BENCH_WITH_PCL
  if (wants("pcl")) append(MakePclMethods(opt.voxel_sizes_m));
#else
  if (wants("pcl")) skipped.push_back("pcl (PCL not found at configure time)");
#endif
#ifdef STRUX_BENCH_WITH_OPENCV_RGBD
  if (wants("opencv")) append(MakeOpencvMethods());
#else
  if (wants("opencv")) skipped.push_back("opencv (opencv_rgbd not found at configure time)");
#endif
  for (const auto& s : skipped) std::cerr << "strux-bench: skipping peer " << s << "\n";
  if (!opt.methods.empty()) methods = FilterMethods(std::move(methods), opt.methods);

  if (methods.empty()) throw std::runtime_error("no method to run");
  std::vector<Row> rows;
  std::ostringstream md;
  md << "## strux-bench planes\n\n"
     << "CPU: " << CpuModel() << "; " << pinning << "; " << opt.repeats
     << " timed repeat(s) per frame (1 for methods slower than " << kSlowMs
     << " ms) after one warm-up; times from the raw 640x480 depth image "
        "to the final planes.\n";
  if (!skipped.empty()) md << "Skipped peers: " << Join(skipped, "; ") << ".\n";

  // ---- Real frames ----
  if (opt.real) {
    std::optional<std::vector<RgbdFrame>> real;
    try {
      real = testing::LoadRedkitchen(opt.data_dir, /*load_color=*/false);
    } catch (const std::exception& e) {
      std::cerr << "strux-bench: cannot read " << opt.data_dir << ": " << e.what() << "\n";
    }
    std::ifstream gin(opt.data_dir + "/gravity-direction.txt");
    Eigen::Vector3d gravity;
    if (real && !(gin >> gravity.x() >> gravity.y() >> gravity.z())) real.reset();
    if (!real) {
      std::cerr << "strux-bench: real data not found in '" << opt.data_dir
                << "' (needs the redkitchen-150-199 frames and gravity-direction.txt); "
                   "skipping the real-data part\n";
      md << "\nReal data not found in `" << opt.data_dir << "`: real-data part skipped.\n";
    } else {
      const Eigen::Vector3d up = -gravity.normalized();
      const Plane floor_world = testing::ReferenceFloorWorld(*real);
      std::vector<BenchFrame> frames;
      for (const auto& f : *real) frames.push_back({f.depth, f.camera, {}});
      // How much of the reference floor each frame shows: an upper bound for "true floor".
      std::vector<size_t> floor_pixels;
      int floor_visible = 0;
      for (const auto& f : *real) {
        floor_pixels.push_back(FloorPixels(f, floor_world));
        floor_visible += floor_pixels.back() >= kMinVisiblePixels ? 1 : 0;
      }
      const auto stats = RunAll(methods, frames, opt.repeats, "real",
                                [&](const MethodOutput& out, size_t f, MethodStats& s) {
                                  ScoreReal(out, (*real)[f], floor_world, up, s);
                                });
      const double ref_ms = ReferenceMs(methods, stats);
      if (!opt.frames_csv_path.empty()) {
        std::ofstream fc(opt.frames_csv_path);
        if (!fc) throw std::runtime_error(opt.frames_csv_path + ": cannot write");
        fc << "method,frame,planes,floor_found,floor_angle_deg,floor_dd_cm,lowest_is_floor,"
              "lowest_angle_deg,lowest_dd_cm,lowest_height_m,floor_pixels\n";
        fc << "\"reference floor\"";
        for (size_t f = 0; f < frames.size(); ++f) {
          fc << (f ? "\"reference floor\"," : ",") << (*real)[f].depth_name << ",,,,,,,,"
             << floor_pixels[f] << "\n";
        }
        for (size_t k = 0; k < methods.size(); ++k) {
          for (const auto& l : stats[k].frame_lines)
            fc << "\"" << methods[k]->Name() << "\"," << l << "\n";
        }
      }
      const double ref_floor_deg =
          std::acos(std::clamp(std::abs(floor_world.normal.dot(up)), 0.0, 1.0)) / kDeg;
      const int n = static_cast<int>(frames.size());
      md << "\n### Real frames: " << n << " x " << frames[0].camera.width << "x"
         << frames[0].camera.height << " (" << opt.data_dir << ")\n\n"
         << "True floor = the frame's planes contain the reference floor "
            "(ReferenceFloorWorld, fitted to all frames; its normal is "
         << Fmt(ref_floor_deg, 2)
         << " deg from gravity-direction.txt) within 2 deg and 3 cm. The reference floor is "
            "visible (>= "
         << kMinVisiblePixels << " pixels within 3 cm of it) in " << floor_visible << "/" << n
         << " frames. \"lowest horizontal\" = "
            "the method's lowest plane whose world normal is within 10 deg of up and whose "
            "extent (sqrt(12 lambda1) x sqrt(12 lambda2) of its inliers) is >= 0.10 m^2 is that "
            "floor. Floor angle and offset std are over the frames "
            "where the floor was found (best-matching plane). x strux = median time / strux "
            "default median CPU time in this run (CPU time of the pinned process: on a shared "
            "machine it "
            "is not inflated by preemption as wall time is).\n\n"
         << "| method | CPU ms/frame (median) | wall ms/frame (median) | x strux (CPU) | "
            "planes/frame | points/frame | true floor "
            "(any plane) | true floor (lowest horizontal) | floor angle to gravity (deg) | floor "
            "offset std (cm) |\n"
         << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
      for (size_t k = 0; k < methods.size(); ++k) {
        const MethodStats& s = stats[k];
        const double ms = Median(s.wall_ms), cpu = Median(s.cpu_ms);
        const double planes = s.planes / std::max(1, s.frames);
        md << "| " << methods[k]->Name() << " | " << Fmt(cpu, cpu < 10 ? 2 : 1) << " | "
           << Fmt(ms, ms < 10 ? 2 : 1) << " | " << Ratio(cpu, ref_ms) << " | " << Fmt(planes, 1)
           << " | " << Fmt(s.input_points / std::max(1, s.frames), 0) << " | " << s.floor_any << "/"
           << n << " | " << s.floor_lowest << "/" << n << " | " << Fmt(Mean(s.floor_gravity_deg), 2)
           << " | " << Fmt(100.0 * StdDev(s.floor_offset_m), 2) << " |\n";
        rows.push_back({"real",
                        methods[k]->Name(),
                        {{"median_ms", ms},
                         {"cpu_ms", cpu},
                         {"p90_ms", Percentile(s.wall_ms, 0.9)},
                         {"cpu_p90_ms", Percentile(s.cpu_ms, 0.9)},
                         {"ratio_to_strux_cpu", cpu / ref_ms},
                         {"floor_angle_to_reference_deg", Mean(s.floor_ref_deg)},
                         {"planes_per_frame", planes},
                         {"input_points_per_frame", s.input_points / std::max(1, s.frames)},
                         {"timed_runs", static_cast<double>(s.wall_ms.size())},
                         {"frames", n},
                         {"floor_any", s.floor_any},
                         {"floor_lowest_horizontal", s.floor_lowest},
                         {"floor_angle_to_gravity_deg", Mean(s.floor_gravity_deg)},
                         {"floor_offset_std_cm", 100.0 * StdDev(s.floor_offset_m)}}});
      }
    }
  }

  // ---- Synthetic frames ----
  if (opt.synthetic) {
    const std::vector<BenchFrame> frames = SyntheticFrames();
    const auto stats = RunAll(methods, frames, opt.repeats, "synthetic",
                              [&](const MethodOutput& out, size_t f, MethodStats& s) {
                                ScoreSynthetic(out, frames[f], s);
                              });
    const double ref_ms = ReferenceMs(methods, stats);
    md << "\n### Synthetic frames: " << frames.size()
       << " poses of a 5 x 4 x 2.7 m box room with a 0.75 m table, 640x480, Kinect noise\n\n"
       << "A ground-truth plane (visible on >= " << kMinVisiblePixels
       << " pixels) is found when a detected plane is within " << kMatchAngleDeg << " deg and "
       << 100 * kMatchOffsetM
       << " cm of it; errors are means over the found ones (camera frame).\n\n"
       << "| method | CPU ms/frame (median) | wall ms/frame (median) | x strux (CPU) | floor found "
          "| floor normal err (deg) | floor "
          "offset err (cm) | walls found | wall normal err (deg) | wall offset err (cm) |\n"
       << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (size_t k = 0; k < methods.size(); ++k) {
      const MethodStats& s = stats[k];
      const double ms = Median(s.wall_ms), cpu = Median(s.cpu_ms);
      auto get = [](const std::map<std::string, int>& m, const std::string& key) {
        const auto it = m.find(key);
        return it == m.end() ? 0 : it->second;
      };
      auto errs = [](const std::map<std::string, std::vector<double>>& m, const std::string& key) {
        const auto it = m.find(key);
        return it == m.end() ? std::nan("") : Mean(it->second);
      };
      md << "| " << methods[k]->Name() << " | " << Fmt(cpu, cpu < 10 ? 2 : 1) << " | "
         << Fmt(ms, ms < 10 ? 2 : 1) << " | " << Ratio(cpu, ref_ms) << " | "
         << get(s.found, "floor") << "/" << get(s.total, "floor") << " | "
         << Fmt(errs(s.angle_err_deg, "floor"), 2) << " | "
         << Fmt(errs(s.offset_err_cm, "floor"), 2) << " | " << get(s.found, "wall") << "/"
         << get(s.total, "wall") << " | " << Fmt(errs(s.angle_err_deg, "wall"), 2) << " | "
         << Fmt(errs(s.offset_err_cm, "wall"), 2) << " |\n";
      rows.push_back({"synthetic",
                      methods[k]->Name(),
                      {{"median_ms", ms},
                       {"cpu_ms", cpu},
                       {"ratio_to_strux_cpu", cpu / ref_ms},
                       {"planes_per_frame", s.planes / std::max(1, s.frames)},
                       {"input_points_per_frame", s.input_points / std::max(1, s.frames)},
                       {"timed_runs", static_cast<double>(s.wall_ms.size())},
                       {"floor_found", get(s.found, "floor")},
                       {"floor_total", get(s.total, "floor")},
                       {"floor_normal_err_deg", errs(s.angle_err_deg, "floor")},
                       {"floor_offset_err_cm", errs(s.offset_err_cm, "floor")},
                       {"wall_found", get(s.found, "wall")},
                       {"wall_total", get(s.total, "wall")},
                       {"wall_normal_err_deg", errs(s.angle_err_deg, "wall")},
                       {"wall_offset_err_cm", errs(s.offset_err_cm, "wall")}}});
    }
  }

  std::cout << md.str() << std::flush;
  if (!opt.csv_path.empty()) WriteCsv(opt.csv_path, rows);
  if (!opt.json_path.empty()) WriteJson(opt.json_path, rows, CpuModel(), pinning, opt.repeats);
  return 0;
}

}  // namespace strux::bench
