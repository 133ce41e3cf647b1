#pragma once
/// \file segmenter_options.hpp
/// The segmentation options of `strux detect` (--segmenter onnx|labels|none, --model, --classes,
/// --labels, --confidence, --instances, --gravity, --camera-height, --no-masks, --sync) and the
/// run that writes components.jsonl (+ masks/) beside planes.jsonl, and the --config loader.
/// Header-only, apps-internal: shared by apps/cmd_detect.cpp and apps/cmd_demo.cpp (the demo runs
/// exactly `strux detect --segmenter labels`).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "backends/labels/class_map_yaml.hpp"
#include "backends/labels/labels_segmenter.hpp"
#include "io/components_writer.hpp"
#include "io/config_yaml.hpp"
#include "io/dataset.hpp"
#include "io/jsonl_writer.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/pipeline/runtime.hpp"
#ifdef STRUX_HAS_ONNX_BACKEND
#include "backends/onnx/onnx_segmenter.hpp"
#endif

namespace strux::apps {

/// Command-line options of the semantic pipeline.
struct SegmenterOptions {
  std::string segmenter;       ///< "", "onnx", "labels" or "none" ("" = planes only).
  std::string model;           ///< --model MODEL.onnx (onnx).
  std::string classes;         ///< --classes PRESET|FILE.
  std::string labels_dir;      ///< --labels DIR (labels).
  std::string confidence_dir;  ///< --confidence DIR (labels).
  std::string instances_dir;   ///< --instances DIR (labels).
  std::string gravity;         ///< --gravity x,y,z (world frame).
  double camera_height_m = 0;  ///< --camera-height metres.
  bool no_masks = false;       ///< --no-masks.
  bool sync = false;           ///< --sync: single-threaded runtime.
};

/// Adds the segmentation options to `sub`.
inline void AddSegmenterOptions(CLI::App* sub, SegmenterOptions& o) {
  sub->add_option("--segmenter", o.segmenter,
                  "Building components too: onnx (network), labels (images from disk) or none "
                  "(geometry only); writes DIR/components.jsonl and DIR/masks/")
      ->check(CLI::IsMember({"onnx", "labels", "none"}));
  sub->add_option("--model", o.model, "ONNX model (MODEL.yaml beside it), for --segmenter onnx");
  sub->add_option("--classes", o.classes,
                  "Class map: ade20k, coco-panoptic, nyu40, scannet-raw or a YAML file "
                  "(default: the model's; nyu40 for labels)");
  sub->add_option("--labels", o.labels_dir, "Label image folder, for --segmenter labels");
  sub->add_option("--confidence", o.confidence_dir, "8-bit confidence image folder (labels)");
  sub->add_option("--instances", o.instances_dir, "16-bit instance image folder (labels)");
  sub->add_option("--gravity", o.gravity,
                  "Gravity direction x,y,z in the world frame of the poses (camera frame for "
                  "unposed frames); default: the dataset's, else estimated per frame");
  sub->add_option("--camera-height", o.camera_height_m,
                  "Camera height above the floor, metres (default: lowest floor seen)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-masks", o.no_masks, "Do not write DIR/masks/<frame>.png");
  sub->add_flag("--sync", o.sync, "Run the stages on one thread (same output, slower)");
}

/// Collects the field names of a config (VisitFields visitor).
struct FieldNames {
  std::vector<std::string> names;
  template <class F>
  void operator()(const char* name, F&) {
    names.emplace_back(name);
  }
};

/// The stage sections a pipeline YAML may have at its top level (PipelineConfig's fields).
inline std::vector<std::string> PipelineSections() {
  FieldNames names;
  pipeline::PipelineConfig cfg;
  pipeline::PipelineConfig::VisitFields(cfg, names);
  return names.names;
}

/// Loads --config: a pipeline YAML (a map with any of the top-level sections sensor:,
/// detector:, semantic:, fusion:, validation:, completion:, free_top_memory:, keyframes:; keys =
/// field names, see docs/cli.md) into the whole PipelineConfig, else a legacy file with only
/// detector fields at the top level into PipelineConfig::detector. An empty path gives the
/// defaults. Throws io::InputError naming the file, the key path and the problem (unknown key,
/// bad value, failed validation).
inline pipeline::PipelineConfig LoadPipelineConfig(const std::string& path) {
  pipeline::PipelineConfig cfg;
  if (path.empty()) return cfg;
  const YAML::Node root = io::LoadYamlFile(path);
  bool is_pipeline = false;
  if (root.IsMap()) {
    for (const auto& k : PipelineSections()) is_pipeline |= static_cast<bool>(root[k]);
  }
  if (is_pipeline) return io::ConfigFromYaml<pipeline::PipelineConfig>(root, path);
  cfg.detector = io::ConfigFromYaml<detection::PlaneDetectorConfig>(root, path);
  return cfg;
}

/// A small text output (the effective config) that appears under its final name only when the
/// run succeeds, like planes.jsonl: the constructor removes a stale PATH and writes
/// PATH.partial, Commit() renames it to PATH, an uncommitted file is removed on destruction.
class PendingTextFile {
 public:
  /// Creates the folder of `path` if needed. Throws io::InputError when the write fails.
  PendingTextFile(const std::string& path, const std::string& text)
      : path_(path), partial_(path + ".partial") {
    std::error_code ec;
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    std::filesystem::remove(path_, ec);
    std::ofstream f(partial_);
    f << text;
    if (!f) throw io::InputError(partial_, "cannot write");
  }
  ~PendingTextFile() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
  PendingTextFile(const PendingTextFile&) = delete;
  PendingTextFile& operator=(const PendingTextFile&) = delete;
  /// Renames PATH.partial to PATH; returns PATH.
  const std::string& Commit() {
    std::error_code ec;
    std::filesystem::rename(partial_, path_, ec);
    if (ec) throw io::InputError(path_, "cannot rename " + partial_ + ": " + ec.message());
    committed_ = true;
    return path_;
  }

 private:
  std::string path_, partial_;
  bool committed_ = false;
};

/// Parses a comma-separated list of finite numbers given to `option` (e.g. "--gravity");
/// throws std::runtime_error naming the option and the bad token.
inline std::vector<double> ParseNumberList(const std::string& option, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size() || !std::isfinite(x))
      throw std::runtime_error(option + " '" + text + "': '" + tok + "' is not a number");
    v.push_back(x);
  }
  return v;
}

/// Parses "x,y,z" into a non-zero vector; throws std::runtime_error naming the option.
inline Eigen::Vector3d ParseGravity(const std::string& text) {
  const std::vector<double> v = ParseNumberList("--gravity", text);
  if (v.size() != 3) throw std::runtime_error("--gravity '" + text + "': expected x,y,z");
  const Eigen::Vector3d g(v[0], v[1], v[2]);
  if (g.norm() < 1e-9) throw std::runtime_error("--gravity '" + text + "': zero vector");
  return g.normalized();
}

/// The segmenter and class map the options ask for.
struct SegmenterSetup {
  std::unique_ptr<semantics::Segmenter> segmenter;  ///< nullptr for none.
  semantics::ClassMap class_map;                    ///< Class map of its labels.
};

/// Builds the segmenter; throws with a clear message for missing or contradictory options.
inline SegmenterSetup MakeSegmenter(const SegmenterOptions& o) {
  SegmenterSetup s;
  if (o.segmenter == "onnx") {
#ifdef STRUX_HAS_ONNX_BACKEND
    if (o.model.empty()) throw std::runtime_error("--segmenter onnx needs --model MODEL.onnx");
    auto onnx = std::make_unique<onnx::OnnxSegmenter>(o.model);
    s.class_map = o.classes.empty() ? onnx->class_map() : io::LoadClassMap(o.classes);
    if (s.class_map.num_classes != onnx->config().num_classes)
      throw std::runtime_error("--classes '" + o.classes + "' has " +
                               std::to_string(s.class_map.num_classes) + " classes, the model " +
                               std::to_string(onnx->config().num_classes));
    s.segmenter = std::move(onnx);
#else
    throw std::runtime_error("strux was built without the ONNX backend (STRUX_WITH_ONNX=OFF)");
#endif
  } else if (o.segmenter == "labels") {
    if (o.labels_dir.empty()) throw std::runtime_error("--segmenter labels needs --labels DIR");
    s.class_map = io::LoadClassMap(o.classes.empty() ? "nyu40" : o.classes);
    io::LabelsSegmenterConfig c;
    c.labels_dir = o.labels_dir;
    c.confidence_dir = o.confidence_dir;
    c.instances_dir = o.instances_dir;
    c.num_classes = s.class_map.num_classes;
    c.class_map_name = s.class_map.name;
    s.segmenter = std::make_unique<io::LabelsSegmenter>(c);
  } else {
    s.class_map = io::LoadClassMap(o.classes.empty() ? "nyu40" : o.classes);
  }
  if (o.segmenter != "onnx" && !o.model.empty())
    throw std::runtime_error("--model is only used with --segmenter onnx");
  if (o.segmenter != "labels" && !o.labels_dir.empty())
    throw std::runtime_error("--labels is only used with --segmenter labels");
  return s;
}

/// Reads the selected frames of a dataset in order, skipping bad frames with a warning.
class DatasetSource final : public pipeline::FrameSource {
 public:
  DatasetSource(const io::Dataset& dataset, std::vector<size_t> indices)
      : dataset_(dataset), indices_(std::move(indices)) {}
  std::optional<RgbdFrame> Next() override {
    while (next_ < indices_.size()) {
      const size_t i = indices_[next_++];
      try {
        return dataset_.Read(i);
      } catch (const io::BadFrameError& e) {
        std::fprintf(stderr, "strux detect: warning: skipping frame %zu: %s\n", i, e.what());
        ++skipped_;
      }
    }
    return std::nullopt;
  }
  size_t skipped() const { return skipped_; }

 private:
  const io::Dataset& dataset_;
  std::vector<size_t> indices_;
  size_t next_ = 0;
  size_t skipped_ = 0;
};

/// Writes planes.jsonl, components.jsonl and masks/ for each result.
class DetectSink final : public pipeline::ResultSink {
 public:
  DetectSink(const std::string& out_dir, bool masks)
      : out_dir_(out_dir),
        masks_(masks),
        planes_(out_dir, "planes.jsonl"),
        components_(out_dir, "components.jsonl") {}
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult& r) override {
    io::PlanesRecord rec;
    rec.frame = frame.index;
    rec.timestamp = frame.timestamp;
    rec.time_ms = r.timings.detect_ms;
    rec.planes = &r.planes;
    rec.T_world_camera = frame.T_world_camera;
    planes_.Write(io::PlanesRecordJson(rec));
    components_.Write(io::ComponentsRecordJson(r));
    if (masks_)
      io::WriteComponentMask(io::ComponentMaskPath(out_dir_, frame.index), io::ComponentMask(r));
    pipeline_ms.push_back(r.timings.PipelineMs());
    segment_ms.push_back(r.timings.segment_ms);
    for (const auto& c : r.components)
      (c.label == semantics::SemanticClass::kWall ? walls : floors)++;
  }
  std::pair<std::string, std::string> Commit() { return {planes_.Commit(), components_.Commit()}; }
  std::vector<double> pipeline_ms, segment_ms;
  size_t walls = 0, floors = 0;

 private:
  std::string out_dir_;
  bool masks_;
  io::JsonlWriter planes_, components_;
};

inline double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// What RunComponentsDetect did.
struct ComponentsRunSummary {
  size_t frames = 0;                ///< Keyframes processed.
  size_t skipped = 0;               ///< Unreadable frames skipped.
  size_t walls = 0, floors = 0;     ///< Components written.
  double wall_s = 0.0;              ///< Wall-clock time of the run, seconds.
  double median_pipeline_ms = 0.0;  ///< Median per frame, without the segmenter.
  double median_segment_ms = 0.0;   ///< Median segmenter time per frame.
  std::string planes_path, components_path, config_path;  ///< Files written.
};

/// Runs the whole pipeline over the selected frames (the runtime: geometry and semantics on two
/// threads unless --sync) and writes DIR/planes.jsonl, DIR/components.jsonl, DIR/masks/ and
/// DIR/pipeline_config.yaml (all under their final names only on success). `cfg` is the
/// effective config before the command-line overrides in `o` (--camera-height). `extra_sinks`
/// also receive every result, in frame order (the demo scores them). Throws when no frame
/// could be processed.
inline ComponentsRunSummary RunComponentsDetect(
    const io::Dataset& dataset, const std::vector<size_t>& selected, pipeline::PipelineConfig cfg,
    const SegmenterOptions& o, const std::string& out_dir, bool quiet,
    const std::vector<pipeline::ResultSink*>& extra_sinks = {}) {
  if (o.camera_height_m > 0) cfg.validation.camera_height_m = o.camera_height_m;
  cfg.Validate();
  SegmenterSetup seg = MakeSegmenter(o);
  std::optional<Eigen::Vector3d> gravity =
      o.gravity.empty() ? dataset.GravityWorld() : std::optional(ParseGravity(o.gravity));
  pipeline::Pipeline pipe(cfg, seg.class_map, gravity);
  DetectSink sink(out_dir, !o.no_masks);  // creates out_dir
  // The effective configuration, loadable again with --config.
  PendingTextFile config_file(out_dir + "/pipeline_config.yaml",
                              "# strux detect --dataset " + dataset.Describe() + " --segmenter " +
                                  o.segmenter + "\n" + io::ConfigToYaml(cfg));
  DatasetSource source(dataset, selected);
  std::vector<pipeline::ResultSink*> sinks{&sink};
  sinks.insert(sinks.end(), extra_sinks.begin(), extra_sinks.end());
  pipeline::Runtime runtime(pipe, seg.segmenter.get(), sinks);
  const auto t0 = std::chrono::steady_clock::now();
  if (o.sync) {
    while (runtime.SpinOnce(source)) {
    }
  } else {
    runtime.Spin(source);
  }
  ComponentsRunSummary sum;
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink.pipeline_ms.empty())
    throw std::runtime_error("no frame of " + dataset.Describe() + " could be processed");
  std::tie(sum.planes_path, sum.components_path) = sink.Commit();
  sum.config_path = config_file.Commit();
  sum.frames = sink.pipeline_ms.size();
  sum.skipped = source.skipped();
  sum.walls = sink.walls;
  sum.floors = sink.floors;
  sum.median_pipeline_ms = MedianOf(sink.pipeline_ms);
  sum.median_segment_ms = MedianOf(sink.segment_ms);
  if (!quiet) {
    std::printf(
        "strux detect: %zu frames (%zu skipped), %zu walls + %zu floors; median %.2f ms/frame "
        "pipeline without segmenter, %.2f ms segmenter; %.1f frames/s end-to-end -> %s, %s\n",
        sum.frames, sum.skipped, sum.walls, sum.floors, sum.median_pipeline_ms,
        sum.median_segment_ms, sum.wall_s > 0 ? sum.frames / sum.wall_s : 0.0,
        sum.planes_path.c_str(), sum.components_path.c_str());
  }
  return sum;
}

}  // namespace strux::apps
