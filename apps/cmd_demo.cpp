/// \file cmd_demo.cpp
/// strux demo: renders a small synthetic apartment sequence (with label_pred/ and confidence/),
/// reads it back through the TUM reader, runs the whole pipeline exactly as `strux detect
/// --segmenter labels` does (RunComponentsDetect in apps/components_run.hpp) and scores the
/// components against the exact ground truth with the metric of `strux eval frames` (strux::eval),
/// then maps the sequence as `strux map --segmenter labels` does (RunMap in apps/map_run.hpp, into
/// DIR/map) and scores the map with the metric of `strux eval map`.
#include <malloc.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/components_run.hpp"
#include "apps/config_loading.hpp"
#include "apps/detect_io.hpp"
#include "apps/map_run.hpp"
#include "apps/output_staging.hpp"
#include "apps/run_interrupt.hpp"
#include "apps/segmenter_factory.hpp"
#include "eval/frame_eval.hpp"
#include "eval/map_eval.hpp"
#include "eval/synth_eval.hpp"
#include "io/components_writer.hpp"
#include "io/dataset.hpp"
#include "synth/ground_truth.hpp"
#include "synth/ground_truth_io.hpp"
#include "synth/presets.hpp"
#include "synth/sequence.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct DemoOptions {
  std::string out_dir;
  std::string preset = "apartment";
  uint64_t seed = 1;
  int frames = 60;
  double rate_hz = 5.0;
  std::string seg_noise = "medium";
  std::string method;
  std::string config_path;
  bool keep = false;
  bool sync = false;
  bool per_frame = true;
};

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// Scores every pipeline result against the synth ground truth as it arrives (frame order) with
/// eval::EvaluateFrame, per class, and prints one row per frame.
class ScoringSink final : public pipeline::ResultSink {
 public:
  ScoringSink(const std::string& gt_dir, const synth::GroundTruthScene& scene,
              const eval::FrameEvalConfig& cfg, bool print)
      : gt_dir_(gt_dir), scene_(scene), cfg_(cfg), print_(print) {
    for (const auto& s : scene.surfaces) {  // instance id -> component id
      if (s.id < 0) continue;
      if (static_cast<size_t>(s.id) >= to_comp_.size())
        to_comp_.resize(static_cast<size_t>(s.id) + 1, -1);
      to_comp_[static_cast<size_t>(s.id)] = s.component_id;
    }
    if (print_) {
      std::printf("%5s %6s %5s %5s %6s %8s | %7s %7s %4s | %7s\n", "frame", "planes", "sem",
                  "walls", "floors", "rejected", "wall TP", "floor TP", "FP", "pipe ms");
    }
  }

  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult& r) override {
    if (!frame.T_world_camera) throw std::runtime_error("strux demo: frame without a pose");
    const Image<uint16_t> instance = synth::ReadInstanceImage(
        synth::GroundTruthImagePath(gt_dir_, "instance", frame.color_name));
    Image<int> comp_img(instance.width, instance.height, 1, -1);
    for (size_t i = 0; i < instance.data.size(); ++i) {
      const uint16_t id = instance.data[i];
      if (id > 0 && id < to_comp_.size()) comp_img.data[i] = to_comp_[id];
    }
    const auto visible =
        synth::VisibleComponents(scene_, instance, *frame.T_world_camera, 1, {"wall", "floor"});
    const Image<uint16_t> mask = io::ComponentMask(r);
    eval::Counts row, by_class[2];  // this frame: all, walls, floors
    int k = 0;
    for (const char* label : {"wall", "floor"}) {
      std::vector<eval::GtView> gt;
      for (const auto& vc : visible)
        if (vc.type == label) gt.push_back({vc.component_id, vc.type, vc.plane_cam, vc.pixels});
      std::vector<eval::DetectionView> det;
      for (size_t i = 0; i < r.components.size(); ++i) {
        const auto& c = r.components[i];
        if (ToString(c.label) == std::string(label))
          det.push_back({label, c.plane_cam, static_cast<int>(i) + 1});
      }
      const eval::Counts c = eval::EvaluateFrame(gt, comp_img, det, mask, cfg_);
      per_class[label] += c;
      by_class[k++] = c;
      row += c;
    }
    planes += r.planes.size();
    kept += r.components.size();
    for (const auto& rp : r.rejected) ++reasons[ToString(rp.reason)];
    rejected += r.rejected.size();
    detect_ms.push_back(r.timings.detect_ms);
    segment_ms.push_back(r.timings.segment_ms);
    semantic_ms.push_back(r.timings.semantic_ms);
    fusion_ms.push_back(r.timings.fusion_ms);
    validation_ms.push_back(r.timings.validation_ms);
    pipeline_ms.push_back(r.timings.PipelineMs());
    if (print_) {
      size_t walls = 0;
      for (const auto& c : r.components) walls += c.label == semantics::SemanticClass::kWall;
      const eval::Counts& w = by_class[0];
      const eval::Counts& f = by_class[1];
      std::printf("%5zu %6zu %5zu %5zu %6zu %8zu | %3ld / %-2ld %3ld / %-3ld %3ld | %7.2f\n",
                  r.frame_index, r.planes.size(), r.semantic_planes.size(), walls,
                  r.components.size() - walls, r.rejected.size(), w.tp, w.tp + w.fn, f.tp,
                  f.tp + f.fn, row.fp, r.timings.PipelineMs());
    }
  }

  std::map<std::string, eval::Counts> per_class;  ///< "wall", "floor": summed counts.
  std::map<std::string, size_t> reasons;          ///< Rejection reason -> planes.
  size_t planes = 0, kept = 0, rejected = 0;
  std::vector<double> detect_ms, segment_ms, semantic_ms, fusion_ms, validation_ms, pipeline_ms;

 private:
  std::string gt_dir_;
  const synth::GroundTruthScene& scene_;
  eval::FrameEvalConfig cfg_;
  bool print_;
  std::vector<int> to_comp_;
};

void PrintPrf(const char* name, const eval::Counts& c) {
  std::printf("  %-7s P %.3f  R %.3f  F1 %.3f   (TP %ld, FN %ld, FP %ld, visible %ld)\n", name,
              c.Precision(), c.Recall(), c.F1(), c.tp, c.fn, c.fp, c.tp + c.fn);
}

/// "1 room", "2 rooms".
std::string Count(int n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Maps the sequence `dir` as `strux map --segmenter labels` does, into `map_dir`, and prints the
/// map against the ground truth (the metric of `strux eval map`); `shown_map_dir` is the folder
/// the map will be in once published.
void RunDemoMap(const io::Dataset& dataset, const std::vector<size_t>& frames,
                const pipeline::PipelineConfig& pcfg, const SegmenterOptions& seg,
                const std::string& dir, const std::string& map_dir,
                const std::string& shown_map_dir, const synth::GroundTruthScene& gt, bool kept) {
  const MapRunSummary map = RunMap(dataset, frames, pcfg, seg, map_dir, /*quiet=*/true);
  const eval::MapEvalConfig mcfg;  // the defaults of `strux eval map`
  const eval::MapSequenceResult res = eval::EvaluateMapSequence(dir, map_dir, mcfg);
  int gt_rooms = 0, gt_corridors = 0;
  for (const auto& r : gt.rooms) (r.type == "corridor" ? gt_corridors : gt_rooms)++;
  std::printf(
      "\nmap (as strux map --segmenter labels) -> %s: %zu frames mapped, %d keyframes; mapping "
      "%.2f ms/frame (median), rooms + scene graph %.1f ms\n",
      shown_map_dir.c_str(), map.frames_mapped, map.nodes.keyframe, map.median_map_ms,
      map.graph_ms);
  std::printf(
      "  components: %d (%s, %s) for %d ground-truth planes seen (as strux eval map: >= %d px in "
      ">= %d frames): P %.3f  R %.3f  F1 %.3f   (TP %d, FN %d, FP %d)\n",
      res.map_components, Count(map.walls, "wall", "walls").c_str(),
      Count(map.floors, "floor", "floors").c_str(), res.required_units, mcfg.min_pixels,
      mcfg.min_frames, res.components.Precision(), res.components.Recall(), res.components.F1(),
      res.components.tp, res.components.fn, res.components.fp);
  std::printf(
      "  spaces: %s, %s, %s found; the scene has %s and %s (%d and %d walked in); matched by "
      "floor IoU >= %.2f: rooms %d of %d, corridors %d of %d\n",
      Count(map.rooms, "room", "rooms").c_str(),
      Count(map.corridors, "corridor", "corridors").c_str(),
      Count(map.nodes.door, "door", "doors").c_str(), Count(gt_rooms, "room", "rooms").c_str(),
      Count(gt_corridors, "corridor", "corridors").c_str(), res.rooms.tp + res.rooms.fn,
      res.corridors.tp + res.corridors.fn, mcfg.min_room_iou, res.rooms.tp,
      res.rooms.tp + res.rooms.fn, res.corridors.tp, res.corridors.tp + res.corridors.fn);
  if (kept) {
    std::printf("  3D scene graph: open %s/viewer.html in a browser\n", shown_map_dir.c_str());
  } else {
    std::printf(
        "  3D scene graph: run with --keep or --out DIR, then open DIR/map/viewer.html in a "
        "browser (the temporary folder is removed)\n");
  }
}

/// Prints the per-frame part of the demo: components kept and rejected, frame-level P / R / F1
/// (as strux eval frames) and the median stage times.
void PrintDetectSummary(const ComponentsRunSummary& run, const ScoringSink& scoring,
                        const eval::SequenceResult& seq, const eval::FrameEvalConfig& ecfg) {
  std::printf(
      "\nsummary: %zu frames; %zu geometric planes -> %zu components kept (%zu walls, %zu "
      "floors), %zu rejected\n",
      run.frames, scoring.planes, scoring.kept, run.walls, run.floors, scoring.rejected);
  std::string reasons;
  for (const auto& [k, n] : scoring.reasons)
    reasons += (reasons.empty() ? "" : ", ") + k + " " + std::to_string(n);
  std::printf("  rejected by reason: %s\n", reasons.empty() ? "none" : reasons.c_str());
  std::printf(
      "components vs ground truth (frame level, as strux eval frames: normal within %.0f deg, "
      "offset within %.0f cm, coverage >= %.0f%%, >= %d px):\n",
      ecfg.angle_tol_deg, 100 * ecfg.offset_tol_m, 100 * ecfg.min_coverage,
      ecfg.min_visible_pixels);
  PrintPrf("walls",
           scoring.per_class.count("wall") ? scoring.per_class.at("wall") : eval::Counts{});
  PrintPrf("floors",
           scoring.per_class.count("floor") ? scoring.per_class.at("floor") : eval::Counts{});
  PrintPrf("total", seq.counts);
  std::printf(
      "median ms/frame: detect %.2f, segmenter %.2f, semantic %.2f, fusion %.2f, validation "
      "%.2f; pipeline %.2f (without segmenter)\n",
      MedianOf(scoring.detect_ms), MedianOf(scoring.segment_ms), MedianOf(scoring.semantic_ms),
      MedianOf(scoring.fusion_ms), MedianOf(scoring.validation_ms), MedianOf(scoring.pipeline_ms));
}

/// Step 1 of the demo: renders the preset's sequence (with label_pred/ and confidence/, the
/// simulated segmenter) into `dir`; `shown_dir` is where the outputs end up, for the message.
void RenderDemoSequence(const DemoOptions& o, const std::string& dir,
                        const std::string& shown_dir) {
  synth::SynthConfig cfg;
  cfg.seed = o.seed;
  cfg.trajectory.frames = o.frames;
  cfg.trajectory.rate_hz = o.rate_hz;
  cfg.seg_noise = FromString<synth::SegNoiseLevel>(o.seg_noise);
  cfg.write_seg = true;
  std::printf(
      "strux demo: rendering %d frames at %.0f Hz of the '%s' preset (seed %llu, seg-noise %s) "
      "into %s\n",
      o.frames, o.rate_hz, o.preset.c_str(), static_cast<unsigned long long>(o.seed),
      o.seg_noise.c_str(), shown_dir.c_str());
  const auto summary = synth::WriteSynthSequence(synth::MakePreset(o.preset, o.seed), cfg, dir,
                                                 [](size_t, size_t) { ThrowIfInterrupted(); });
  std::printf(
      "  %zu surfaces, %zu building components, %zu rooms; render %.2f ms/frame "
      "(median), sequence written in %.2f s\n",
      summary.scene.surfaces.size(), summary.scene.components.size(), summary.scene.rooms.size(),
      summary.median_render_ms, summary.total_s);
}

void RunDemo(const DemoOptions& o) {
  // Frame buffers are allocated and freed at frame rate: keep them on the heap instead of
  // mmap/munmap, whose page faults cost more than the ray casting itself (notably in VMs).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  const auto t0 = Clock::now();
  if (o.frames < 1) throw std::runtime_error("--frames must be >= 1");
  // 1. Render the sequence (with label_pred/ and confidence/: the simulated segmenter). With
  // --out everything goes to a staging folder in it, published when the demo has succeeded.
  std::string dir = o.out_dir;
  const bool temporary = dir.empty();
  std::optional<OutputStaging> staging;
  if (temporary) {
    std::string tmpl = (fs::temp_directory_path() / "strux-demo-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("strux demo: cannot create a temp folder");
    dir = tmpl;
  } else {
    staging.emplace(o.out_dir, std::vector<std::string>{});
    dir = staging->dir();
  }
  const std::string shown_dir = temporary ? dir : o.out_dir;  // where the outputs end up
  // Remove a temporary folder however the demo ends.
  struct Cleanup {
    std::string dir;
    bool active;
    ~Cleanup() {
      if (!active) return;
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir, temporary && !o.keep};
  RenderDemoSequence(o, dir, shown_dir);

  // 2. Read it back as any TUM sequence and run `strux detect --segmenter labels` on it.
  io::DatasetOptions dopt;
  dopt.load_color = false;  // the estimator and the labels segmenter need depth only
  const auto dataset = io::OpenDataset("tum:" + dir, dopt);
  const synth::GroundTruthScene gt = synth::LoadGroundTruthScene(dir + "/scene.json");
  pipeline::PipelineConfig pcfg = LoadPipelineConfig(o.config_path);
  if (!o.method.empty()) pcfg.detector.method = FromString<detection::Method>(o.method);
  SegmenterOptions seg;
  seg.segmenter = "labels";
  seg.labels_dir = dir + "/label_pred";
  seg.confidence_dir = dir + "/confidence";
  seg.sync = o.sync;
  const std::string pred_dir = dir + "/pred";
  std::printf(
      "  %s; strux detect --segmenter labels --labels label_pred --confidence confidence "
      "(detector %s) -> %s\n\n",
      dataset->Describe().c_str(), ToString(pcfg.detector.method).c_str(),
      (shown_dir + "/pred").c_str());
  std::vector<size_t> all(dataset->size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  eval::FrameEvalConfig ecfg;  // the defaults of `strux eval frames`
  ScoringSink scoring(dir, gt, ecfg, o.per_frame);
  const ComponentsRunSummary run =
      RunComponentsDetect(*dataset, all, pcfg, seg, pred_dir, /*quiet=*/true, {&scoring});

  // 3. Summary. The totals are recomputed from the written files by `strux eval frames`' code.
  const eval::SequenceResult seq = eval::EvaluateSynthSequence(dir, pred_dir, ecfg);
  PrintDetectSummary(run, scoring, seq, ecfg);
  if (scoring.kept == 0) {
    if (temporary && !cleanup.active)
      std::printf("sequence and strux detect output kept in %s\n", dir.c_str());
    throw std::runtime_error("strux demo: the pipeline found no wall or floor component");
  }

  // 4. The building map and 3D scene graph of the same frames.
  RunDemoMap(*dataset, all, pcfg, seg, dir, dir + "/map", shown_dir + "/map", gt, !cleanup.active);
  std::string note;
  if (staging) note = staging->Commit().Describe();
  std::printf("demo total %.2f s\n", Ms(t0, Clock::now()) / 1000.0);
  if (!cleanup.active) {
    std::printf("sequence, strux detect output (pred/) and map (map/) kept in %s%s\n",
                shown_dir.c_str(), note.c_str());
  }
}

}  // namespace

void RegisterDemo(CLI::App& app) {
  auto opts = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Render a synthetic apartment, run the whole pipeline on it (strux detect --segmenter "
      "labels), map it (strux map) and score both against ground truth");
  cmd->add_option(
      "--out", opts->out_dir,
      "Keep the rendered sequence (the detect output in OUT/pred, the map and its viewer.html "
      "in OUT/map) in this folder");
  cmd->add_option("--preset", opts->preset, "Scene preset")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Seed")->capture_default_str();
  cmd->add_option("--frames", opts->frames, "Number of frames")->capture_default_str();
  cmd->add_option("--rate-hz", opts->rate_hz,
                  "Frame rate of the rendered walk (5 Hz: 60 frames cover 12 s of walking)")
      ->capture_default_str();
  cmd->add_option("--seg-noise", opts->seg_noise,
                  "Error level of the simulated segmentation: none, low, medium, high")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "low", "medium", "high"}));
  cmd->add_option("--method", opts->method,
                  "Plane detector: organized or ransac (default: the config's)")
      ->check(CLI::IsMember({"organized", "ransac"}));
  cmd->add_option("--config", opts->config_path, "Pipeline YAML config, as strux detect --config");
  cmd->add_flag("--keep", opts->keep, "Keep the temporary sequence folder");
  cmd->add_flag("--sync", opts->sync, "Run the stages on one thread (same output)");
  cmd->add_flag("!--no-per-frame", opts->per_frame, "Print only the summary");
  cmd->callback([opts] { RunDemo(*opts); });
}

}  // namespace strux::apps
