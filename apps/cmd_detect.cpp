/// strux detect: the geometric estimator (stage 1) on every selected frame of a dataset, written
/// to DIR/planes.jsonl (one JSON object per frame); with --segmenter the whole pipeline, which
/// adds DIR/components.jsonl and DIR/masks/ (apps/segmenter_options.hpp).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.hpp"
#include "apps/segmenter_options.hpp"
#include "io/config_yaml.hpp"
#include "io/dataset.hpp"
#include "io/jsonl_writer.hpp"
#include "strux/detection/plane_detector.hpp"

namespace strux::apps {
namespace {

using Clock = std::chrono::steady_clock;

struct DetectOptions {
  std::string dataset;
  std::string config_path;
  std::string frames;
  size_t stride = 1;
  std::string intrinsics;
  double depth_scale = 0.0;
  std::string method;
  bool quiet = false;
  std::string out_dir;
  SegmenterOptions seg;  // --segmenter ...: the whole pipeline, components.jsonl too
};

/// Half-open frame range [first, last) from "A:B", "A:", ":B" or ":" (B clipped to `size`).
std::pair<size_t, size_t> ParseFrameRange(const std::string& text, size_t size) {
  if (text.empty()) return {0, size};
  const auto colon = text.find(':');
  auto parse = [&](const std::string& s, size_t fallback) -> size_t {
    if (s.empty()) return fallback;
    if (!std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
      throw std::runtime_error("--frames '" + text + "': expected A:B with non-negative integers");
    }
    return static_cast<size_t>(std::stoull(s));
  };
  if (colon == std::string::npos) {
    throw std::runtime_error("--frames '" + text + "': expected A:B (half-open, B optional)");
  }
  const size_t a = parse(text.substr(0, colon), 0);
  const size_t b = std::min(parse(text.substr(colon + 1), size), size);
  if (a >= b) {
    throw std::runtime_error("--frames '" + text + "' selects no frame of the " +
                             std::to_string(size) + "-frame sequence");
  }
  return {a, b};
}

Eigen::Vector4d ParseIntrinsics(const std::string& text) {
  const std::vector<double> v = ParseNumberList("--intrinsics", text);
  if (v.size() != 4) {
    throw std::runtime_error("--intrinsics '" + text + "': expected fx,fy,cx,cy (4 numbers)");
  }
  return {v[0], v[1], v[2], v[3]};
}

/// The effective pipeline config: defaults, then --config (a pipeline YAML, or a legacy
/// detector-only file: LoadPipelineConfig), then --method.
pipeline::PipelineConfig LoadConfig(const DetectOptions& o) {
  pipeline::PipelineConfig cfg = LoadPipelineConfig(o.config_path);
  if (!o.method.empty()) {
    cfg.detector.method = FromString<detection::Method>(o.method);
    try {
      cfg.detector.Validate();
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("--method " + o.method + " with config " +
                               (o.config_path.empty() ? "defaults" : o.config_path) + ": " +
                               e.what());
    }
  }
  return cfg;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// One-line progress bar on stderr (only when stderr is a terminal).
class Progress {
 public:
  Progress(bool enabled, size_t total) : enabled_(enabled), total_(total), start_(Clock::now()) {}
  void Update(size_t done, bool force = false) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double s = std::chrono::duration<double>(now - start_).count();
    const double fps = s > 0 ? done / s : 0.0;
    constexpr int kWidth = 30;
    const int filled = total_ ? static_cast<int>(kWidth * done / total_) : kWidth;
    std::fprintf(stderr, "\r\033[K[%s%s] %zu/%zu  %.1f frames/s", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, ' ').c_str(), done, total_, fps);
    std::fflush(stderr);
    shown_ = true;
  }
  /// Clears the bar so that a warning can be printed on its own line.
  void Clear() {
    if (enabled_ && shown_) std::fprintf(stderr, "\r\033[K");
  }
  void Finish(size_t done) {
    if (!enabled_) return;
    Update(done, true);
    std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  size_t total_;
  Clock::time_point start_;
  Clock::time_point last_{};
  bool shown_ = false;
};

void RunDetect(const DetectOptions& o) {
  io::DatasetOptions dopt;
  if (!o.intrinsics.empty()) dopt.intrinsics = ParseIntrinsics(o.intrinsics);
  if (o.depth_scale != 0.0) dopt.depth_scale = o.depth_scale;
  dopt.load_color = o.seg.segmenter == "onnx";  // the estimator (and labels) need depth only
  const pipeline::PipelineConfig pipeline_cfg = LoadConfig(o);
  const detection::PlaneDetectorConfig& cfg = pipeline_cfg.detector;
  const auto dataset = io::OpenDataset(o.dataset, dopt);
  if (o.stride == 0) throw std::runtime_error("--stride must be >= 1");
  const auto [first, last] = ParseFrameRange(o.frames, dataset->size());
  std::vector<size_t> selected;
  for (size_t i = first; i < last; i += o.stride) selected.push_back(i);
  if (!o.seg.segmenter.empty()) {  // the whole pipeline: planes.jsonl + components.jsonl
    RunComponentsDetect(*dataset, selected, pipeline_cfg, o.seg, o.out_dir, o.quiet);
    return;
  }

  detection::PlaneDetector detector(cfg, pipeline_cfg.sensor);
  io::JsonlWriter writer(o.out_dir, "planes.jsonl");
  // The effective configuration (the sensor and the detector: a pipeline YAML), loadable again
  // with --config; under its final name only when the run succeeds (as planes.jsonl).
  PendingTextFile config_file(o.out_dir + "/detect_config.yaml",
                              "# strux detect --dataset " + o.dataset + "\n" +
                                  io::ConfigToYaml(pipeline_cfg.sensor, "sensor") +
                                  io::ConfigToYaml(cfg, "detector"));

  Progress progress(!o.quiet && ::isatty(::fileno(stderr)) == 1, selected.size());
  std::vector<double> times_ms;
  size_t skipped = 0;
  const auto start = Clock::now();
  // Frames are decoded ahead on worker threads (Read is const and thread-safe) so that image
  // decoding, which costs more than the estimator, overlaps with detection.
  const size_t window = std::max(1u, std::min(3u, std::thread::hardware_concurrency()));
  std::deque<std::future<RgbdFrame>> ahead;
  size_t next = 0;
  auto refill = [&] {
    while (next < selected.size() && ahead.size() < window) {
      const size_t i = selected[next++];
      ahead.push_back(std::async(std::launch::async, [&dataset, i] { return dataset->Read(i); }));
    }
  };
  for (size_t k = 0; k < selected.size(); ++k) {
    const size_t i = selected[k];
    refill();
    std::future<RgbdFrame> pending = std::move(ahead.front());
    ahead.pop_front();
    RgbdFrame frame;
    detection::PlaneDetectionResult result;
    double ms = 0.0;
    try {
      frame = pending.get();
      refill();
      const auto t0 = Clock::now();
      result = detector.Detect(frame.depth, frame.camera);
      ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    } catch (const io::BadFrameError& e) {
      progress.Clear();
      std::fprintf(stderr, "strux detect: warning: skipping frame %zu: %s\n", i, e.what());
      ++skipped;
      continue;
    } catch (const std::invalid_argument& e) {
      progress.Clear();
      std::fprintf(stderr, "strux detect: warning: skipping frame %zu (%s): %s\n", i,
                   frame.depth_name.c_str(), e.what());
      ++skipped;
      continue;
    }
    io::PlanesRecord rec;
    rec.frame = i;
    rec.timestamp = frame.timestamp;
    rec.time_ms = ms;
    rec.planes = &result.planes;
    rec.T_world_camera = frame.T_world_camera;
    writer.Write(io::PlanesRecordJson(rec));
    times_ms.push_back(ms);
    progress.Update(k + 1);
  }
  progress.Finish(selected.size());
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (times_ms.empty()) {
    throw std::runtime_error("no frame of " + dataset->Describe() + " could be processed (" +
                             std::to_string(skipped) + " skipped); " + writer.final_path() +
                             " not written");
  }
  const std::string out_path = writer.Commit();
  config_file.Commit();
  if (!o.quiet) {
    std::printf(
        "strux detect: %zu frames processed, %zu skipped, median %.2f ms/frame (estimator), "
        "%.1f frames/s end-to-end -> %s\n",
        times_ms.size(), skipped, Median(times_ms), wall_s > 0 ? selected.size() / wall_s : 0.0,
        out_path.c_str());
  }
}

}  // namespace

void RegisterDetect(CLI::App& app) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* sub = app.add_subcommand(
      "detect", "Detect planes in every selected frame; writes DIR/planes.jsonl");
  sub->add_option("--dataset", o->dataset,
                  "Dataset spec KIND:DIR, KIND one of tum, icl, scannet, 7scenes")
      ->required();
  sub->add_option("--out", o->out_dir, "Output folder (created if needed)")->required();
  sub->add_option("--config", o->config_path,
                  "YAML config: a pipeline config (sections detector:, semantic:, fusion:, "
                  "validation:, keyframes:; keys = field names) or detector fields only");
  sub->add_option("--frames", o->frames, "Half-open frame range A:B (B optional), e.g. 100:200");
  sub->add_option("--stride", o->stride, "Process every K-th frame of the range")
      ->check(CLI::PositiveNumber);
  sub->add_option("--intrinsics", o->intrinsics, "Override intrinsics: fx,fy,cx,cy (pixels)");
  sub->add_option("--depth-scale", o->depth_scale, "Override raw depth units per metre")
      ->check(CLI::PositiveNumber);
  sub->add_option("--method", o->method, "Plane extraction method (overrides the config)")
      ->check(CLI::IsMember({"organized", "ransac"}));
  sub->add_flag("--quiet", o->quiet, "No progress bar and no summary (warnings still shown)");
  AddSegmenterOptions(sub, o->seg);
  sub->callback([o]() { RunDetect(*o); });
}

}  // namespace strux::apps
