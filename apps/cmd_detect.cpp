/// \file cmd_detect.cpp
/// strux detect: the geometric estimator (stage 1) on every selected frame of a dataset (or one
/// RGB-D pair, --color/--depth: io/single_frame.hpp), written to DIR/planes.jsonl (one JSON
/// object per frame); with --segmenter the whole pipeline, which adds DIR/components.jsonl,
/// DIR/masks/ and DIR/contact.png (apps/components_run.hpp); --overlay adds DIR/overlay/. Both run
/// on the pipeline runtime (strux/pipeline/runtime.hpp) with the dataset source and writers of
/// apps/detect_io.hpp.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/components_run.hpp"
#include "apps/config_loading.hpp"
#include "apps/detect_io.hpp"
#include "apps/option_parsing.hpp"
#include "apps/output_staging.hpp"
#include "apps/progress.hpp"
#include "apps/segmenter_factory.hpp"
#include "io/config_yaml.hpp"
#include "io/dataset.hpp"
#include "io/overlay.hpp"
#include "io/single_frame.hpp"

namespace strux::apps {
namespace {

using Clock = std::chrono::steady_clock;

struct DetectOptions {
  DatasetCliOptions data;    // --dataset, --frames, --stride, --intrinsics, --depth-scale
  std::string color_path;    // --color: one frame's colour image (with --depth)
  std::string depth_path;    // --depth: one frame's depth image (instead of --dataset)
  std::string depth_format;  // --depth-format: its encoding (io::ParseDepthFormat)
  bool overlay = false;      // --overlay: DIR/overlay/<frame>.png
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

/// --intrinsics as "fx,fy,cx,cy" text: a calibration file (io::ReadIntrinsicsFile) is read.
std::string IntrinsicsText(const std::string& option) {
  std::error_code ec;
  if (option.empty() || !std::filesystem::is_regular_file(option, ec)) return option;
  const Eigen::Vector4d k = io::ReadIntrinsicsFile(option);
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%.17g,%.17g,%.17g,%.17g", k[0], k[1], k[2], k[3]);
  return buf;
}

/// The one-frame input of --color/--depth (io::OpenSingleFrame); colour always decoded.
std::unique_ptr<io::Dataset> OpenPair(const DetectOptions& o, const std::string& intrinsics) {
  if (o.depth_path.empty()) throw std::runtime_error("--color " + o.color_path + " needs --depth");
  if (intrinsics.empty()) {
    throw std::runtime_error("--depth " + o.depth_path +
                             " needs --intrinsics fx,fy,cx,cy (pixels) or a calibration file "
                             "(OpenCV YAML/XML: RTAB-Map calib/*.yaml, CAPE calib_params.xml)");
  }
  io::SingleFrameOptions s;
  s.color_path = o.color_path;
  s.depth_path = o.depth_path;
  s.intrinsics = ParseIntrinsics(intrinsics);
  if (!o.depth_format.empty()) {
    try {
      s.depth_format = io::ParseDepthFormat(o.depth_format);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  }
  if (o.data.depth_scale != 0.0) s.depth_scale = o.data.depth_scale;
  return io::OpenSingleFrame(s);
}

/// The input: a --dataset, or one RGB-D pair (--color/--depth); exactly one of them.
std::unique_ptr<io::Dataset> OpenInput(const DetectOptions& o) {
  const bool pair = !o.color_path.empty() || !o.depth_path.empty();
  const bool dataset = !o.data.dataset.empty();
  if (pair && dataset) {
    throw std::runtime_error("--dataset " + o.data.dataset +
                             " and --color/--depth are mutually exclusive: give a dataset, or "
                             "one frame's --depth (and --color)");
  }
  if (!pair && !dataset) {
    throw std::runtime_error(
        "give --dataset KIND:DIR, or one frame as --depth FILE [--color FILE] --intrinsics ...");
  }
  if (!o.depth_format.empty() && !pair)
    throw std::runtime_error("--depth-format applies to --depth (one frame), not to --dataset");
  DatasetCliOptions data = o.data;
  data.intrinsics = IntrinsicsText(o.data.intrinsics);
  if (pair) return OpenPair(o, data.intrinsics);
  // The estimator (and labels) need depth only; colour for onnx and the overlays.
  return io::OpenDataset(data.dataset, ReaderOptions(data, o.seg.segmenter == "onnx" || o.overlay));
}

/// Stage 1 only (no --segmenter): the runtime without a segmenter over every selected frame
/// (no keyframe selection), writing planes.jsonl and detect_config.yaml into the staging folder
/// and publishing them into DIR.
void RunPlanesDetect(const DetectOptions& o, const io::Dataset& dataset,
                     const std::vector<size_t>& selected, pipeline::PipelineConfig cfg,
                     OutputStaging& staging) {
  cfg.keyframes = pipeline::KeyframeConfig{};  // planes.jsonl has a record per selected frame
  pipeline::Pipeline pipe(cfg, semantics::ClassMap::Preset("nyu40"));
  PlanesSink planes(staging.dir());
  // The effective configuration (the sensor and the detector: a pipeline YAML), loadable again
  // with --config; under its final name only when the run succeeds (as planes.jsonl).
  PendingTextFile config_file(staging.dir(), "detect_config.yaml",
                              "# strux detect --dataset " + o.data.dataset + "\n" +
                                  io::ConfigToYaml(cfg.sensor, "sensor") +
                                  io::ConfigToYaml(cfg.detector, "detector"));
  Progress progress(!o.quiet && ::isatty(::fileno(stderr)) == 1, selected);
  DatasetSource source(dataset, selected, [&progress](const std::string& w) { progress.Warn(w); });
  std::vector<pipeline::ResultSink*> sinks{&planes, &progress};
  // --overlay: the pictures of the geometry-labelled components, and their contact sheet.
  std::optional<io::OverlaySink> overlay;
  if (o.overlay)
    sinks.push_back(&overlay.emplace(
        staging.dir(), true, io::ContactSample(selected, io::OverlayConfig{}.contact_frames)));
  pipeline::Runtime runtime(pipe, /*segmenter=*/nullptr, sinks);
  const auto start = Clock::now();
  RunToEnd(runtime, source, o.seg.sync);
  progress.Finish();
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const std::vector<double>& times_ms = planes.detect_ms();
  if (times_ms.empty()) {
    throw std::runtime_error("no frame of " + dataset.Describe() + " could be processed (" +
                             std::to_string(source.skipped()) + " skipped); " +
                             staging.Final(planes.final_path()) + " not written");
  }
  const std::string out_path = staging.Final(planes.Commit());
  config_file.Commit();
  if (overlay) overlay->WriteContactSheet("strux detect: " + dataset.Describe());
  const CommitReport report = staging.Commit();
  if (!o.quiet) {
    std::printf(
        "strux detect: %zu frames processed, %zu skipped, median %.2f ms/frame (estimator), "
        "%.1f frames/s end-to-end -> %s%s\n",
        times_ms.size(), source.skipped(), MedianOf(times_ms),
        wall_s > 0 ? selected.size() / wall_s : 0.0, out_path.c_str(), report.Describe().c_str());
  }
}

void RunDetect(const DetectOptions& o) {
  const pipeline::PipelineConfig cfg = LoadConfig(o);
  const auto dataset = OpenInput(o);
  const std::vector<size_t> selected = SelectFrames(o.data, dataset->size());
  // Every output goes to a staging folder in DIR and is published at the end, all together.
  OutputStaging staging(o.out_dir, AllOutputKinds(kPerFrameOutputs, kMapOutputs));
  if (o.seg.segmenter.empty()) {
    RunPlanesDetect(o, *dataset, selected, cfg, staging);
  } else {  // the whole pipeline: planes.jsonl + components.jsonl
    // --overlay's pictures (the contact sheet is the components run's own).
    std::optional<io::OverlaySink> overlay;
    std::vector<pipeline::ResultSink*> extra;
    if (o.overlay) extra.push_back(&overlay.emplace(staging.dir(), true, std::vector<size_t>{}));
    ComponentsRunSummary sum =
        RunComponentsDetect(*dataset, selected, cfg, o.seg, staging.dir(), o.quiet, extra);
    const CommitReport report = staging.Commit();
    if (!o.quiet) PrintComponentsSummary(FinalPaths(sum, staging), report.Describe());
  }
}

}  // namespace

void RegisterDetect(CLI::App& app) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* sub = app.add_subcommand(
      "detect", "Detect planes in every selected frame; writes DIR/planes.jsonl");
  AddDatasetOptions(sub, o->data);
  // One RGB-D pair instead of a dataset (OpenInput checks that exactly one is given).
  sub->get_option("--dataset")->required(false);
  sub->get_option("--intrinsics")
      ->description(
          "Override intrinsics: fx,fy,cx,cy (pixels), or an OpenCV YAML/XML calibration file "
          "(camera_matrix, IR_intrinsic_params, K); required with --depth");
  sub->get_option("--depth-scale")
      ->description("Override raw depth units per metre (with --depth: the raw format's scale)");
  sub->add_option("--color", o->color_path, "One frame: its colour image (with --depth)");
  sub->add_option("--depth", o->depth_path,
                  "One frame: its depth image, instead of --dataset (needs --intrinsics)");
  sub->add_option("--depth-format", o->depth_format,
                  "Encoding of --depth: auto (default: guessed), mm, tum (5000 per metre), "
                  "nyu-pgm (NYU v2 raw disparity), sun (SUN RGB-D rotated bits), raw "
                  "(--depth-scale)");
  sub->add_flag("--overlay", o->overlay,
                "Also write DIR/overlay/<frame>.png: components in their class colour with ids, "
                "rejected planes outlined with their reason, a legend");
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
