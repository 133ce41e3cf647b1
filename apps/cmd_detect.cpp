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
#include "apps/progress.hpp"
#include "apps/segmenter_factory.hpp"
#include "io/config_yaml.hpp"
#include "io/dataset.hpp"

namespace strux::apps {
namespace {

using Clock = std::chrono::steady_clock;

struct DetectOptions {
  DatasetCliOptions data;  // --dataset, --frames, --stride, --intrinsics, --depth-scale
  std::string config_path;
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
                              "# strux detect --dataset " + o.data.dataset + "\n" +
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
  // The estimator (and labels) need depth only.
  const io::DatasetOptions dopt = ReaderOptions(o.data, o.seg.segmenter == "onnx");
  const pipeline::PipelineConfig cfg = LoadConfig(o);
  const auto dataset = io::OpenDataset(o.data.dataset, dopt);
  const std::vector<size_t> selected = SelectFrames(o.data, dataset->size());
  if (o.seg.segmenter.empty()) {
    RunPlanesDetect(o, *dataset, selected, cfg);
  } else {  // the whole pipeline: planes.jsonl + components.jsonl
    const ComponentsRunSummary sum =
        RunComponentsDetect(*dataset, selected, cfg, o.seg, o.out_dir, o.quiet);
    if (!o.quiet) PrintComponentsSummary(sum);
  }
}

}  // namespace

void RegisterDetect(CLI::App& app) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* sub = app.add_subcommand(
      "detect", "Detect planes in every selected frame; writes DIR/planes.jsonl");
  AddDatasetOptions(sub, o->data);
  sub->add_option("--out", o->out_dir, "Output folder (created if needed)")->required();
  sub->add_option("--config", o->config_path,
                  "YAML config: a pipeline config (sections detector:, semantic:, fusion:, "
                  "validation:, keyframes:; keys = field names) or detector fields only");
  sub->add_option("--method", o->method, "Plane extraction method (overrides the config)")
      ->check(CLI::IsMember({"organized", "ransac"}));
  sub->add_flag("--quiet", o->quiet, "No progress bar and no summary (warnings still shown)");
  AddSegmenterOptions(sub, o->seg);
  sub->callback([o]() { RunDetect(*o); });
}

}  // namespace strux::apps
