/// \file cmd_detect.cpp
/// strux detect: the geometric estimator (stage 1) on every selected frame of a dataset, written
/// to DIR/planes.jsonl (one JSON object per frame); with --segmenter the whole pipeline, which
/// adds DIR/components.jsonl and DIR/masks/ (apps/components_run.hpp). Both run on the pipeline
/// runtime (strux/pipeline/runtime.hpp) with the dataset source and writers of
/// apps/detect_io.hpp.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/components_run.hpp"
#include "apps/config_loading.hpp"
#include "apps/detect_io.hpp"
#include "apps/option_parsing.hpp"
#include "apps/segmenter_factory.hpp"
#include "io/config_yaml.hpp"
#include "io/dataset.hpp"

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

/// One-line progress bar on stderr (only when stderr is a terminal), advanced by each result,
/// with the warnings of skipped frames on their own lines. Thread-safe: the threaded runtime
/// reads frames (and warns) on another thread than the one that delivers the results.
class Progress final : public pipeline::ResultSink {
 public:
  /// `selected`: the frame indices of the run, in order (must outlive the bar).
  Progress(bool enabled, const std::vector<size_t>& selected)
      : enabled_(enabled), selected_(selected), start_(Clock::now()) {}
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult&) override {
    const auto k = std::lower_bound(selected_.begin(), selected_.end(), frame.index);
    std::lock_guard<std::mutex> lock(mu_);
    Draw(static_cast<size_t>(k - selected_.begin()) + 1, false);
  }
  /// Prints `line` (a warning) on its own line, clearing the bar first.
  void Warn(const std::string& line) {
    std::lock_guard<std::mutex> lock(mu_);
    if (enabled_ && shown_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  /// Draws the full bar and ends its line.
  void Finish() {
    std::lock_guard<std::mutex> lock(mu_);
    if (!enabled_) return;
    Draw(selected_.size(), true);
    std::fprintf(stderr, "\n");
  }

 private:
  /// The bar at `done` of the selected frames; at most every 100 ms unless `force`. Needs mu_.
  void Draw(size_t done, bool force) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double s = std::chrono::duration<double>(now - start_).count();
    const double fps = s > 0 ? done / s : 0.0;
    constexpr int kWidth = 30;
    const size_t total = selected_.size();
    const int filled = total ? static_cast<int>(kWidth * done / total) : kWidth;
    std::fprintf(stderr, "\r\033[K[%s%s] %zu/%zu  %.1f frames/s", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, ' ').c_str(), done, total, fps);
    std::fflush(stderr);
    shown_ = true;
  }

  std::mutex mu_;
  bool enabled_;
  const std::vector<size_t>& selected_;
  Clock::time_point start_;
  Clock::time_point last_{};
  bool shown_ = false;
};

/// Stage 1 only (no --segmenter): the runtime without a segmenter over every selected frame
/// (no keyframe selection), writing DIR/planes.jsonl and DIR/detect_config.yaml.
void RunPlanesDetect(const DetectOptions& o, const io::Dataset& dataset,
                     const std::vector<size_t>& selected, pipeline::PipelineConfig cfg) {
  cfg.keyframes = pipeline::KeyframeConfig{};  // planes.jsonl has a record per selected frame
  pipeline::Pipeline pipe(cfg, semantics::ClassMap::Preset("nyu40"));
  PlanesSink planes(o.out_dir);
  // The effective configuration (the sensor and the detector: a pipeline YAML), loadable again
  // with --config; under its final name only when the run succeeds (as planes.jsonl).
  PendingTextFile config_file(o.out_dir, "detect_config.yaml",
                              "# strux detect --dataset " + o.dataset + "\n" +
                                  io::ConfigToYaml(cfg.sensor, "sensor") +
                                  io::ConfigToYaml(cfg.detector, "detector"));
  Progress progress(!o.quiet && ::isatty(::fileno(stderr)) == 1, selected);
  DatasetSource source(dataset, selected, [&progress](const std::string& w) { progress.Warn(w); });
  pipeline::Runtime runtime(pipe, /*segmenter=*/nullptr, {&planes, &progress});
  const auto start = Clock::now();
  RunToEnd(runtime, source, o.seg.sync);
  progress.Finish();
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const std::vector<double>& times_ms = planes.detect_ms();
  if (times_ms.empty()) {
    throw std::runtime_error("no frame of " + dataset.Describe() + " could be processed (" +
                             std::to_string(source.skipped()) + " skipped); " +
                             planes.final_path() + " not written");
  }
  const std::string out_path = planes.Commit();
  config_file.Commit();
  if (!o.quiet) {
    std::printf(
        "strux detect: %zu frames processed, %zu skipped, median %.2f ms/frame (estimator), "
        "%.1f frames/s end-to-end -> %s\n",
        times_ms.size(), source.skipped(), MedianOf(times_ms),
        wall_s > 0 ? selected.size() / wall_s : 0.0, out_path.c_str());
  }
}

void RunDetect(const DetectOptions& o) {
  io::DatasetOptions dopt;
  if (!o.intrinsics.empty()) dopt.intrinsics = ParseIntrinsics(o.intrinsics);
  if (o.depth_scale != 0.0) dopt.depth_scale = o.depth_scale;
  dopt.load_color = o.seg.segmenter == "onnx";  // the estimator (and labels) need depth only
  const pipeline::PipelineConfig cfg = LoadConfig(o);
  const auto dataset = io::OpenDataset(o.dataset, dopt);
  if (o.stride == 0) throw std::runtime_error("--stride must be >= 1");
  const auto [first, last] = ParseFrameRange(o.frames, dataset->size());
  std::vector<size_t> selected;
  for (size_t i = first; i < last; i += o.stride) selected.push_back(i);
  if (o.seg.segmenter.empty()) {
    RunPlanesDetect(o, *dataset, selected, cfg);
  } else {  // the whole pipeline: planes.jsonl + components.jsonl
    RunComponentsDetect(*dataset, selected, cfg, o.seg, o.out_dir, o.quiet);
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
