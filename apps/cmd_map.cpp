/// \file cmd_map.cpp
/// strux map: the per-frame pipeline plus the building map over a posed sequence
/// (strux/pipeline/building_map.hpp), written as the 3D scene graph: DIR/scene_graph.json,
/// DIR/scene_graph.graphml, DIR/map.ply and DIR/viewer.html, next to the per-frame
/// components.jsonl (and planes.jsonl, masks/) of `strux detect --segmenter ...`.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/components_run.hpp"
#include "apps/config_loading.hpp"
#include "apps/detect_io.hpp"
#include "apps/map_run.hpp"
#include "apps/option_parsing.hpp"
#include "apps/output_staging.hpp"
#include "apps/segmenter_factory.hpp"
#include "io/dataset.hpp"
#include "io/posed_dataset.hpp"
#ifdef STRUX_HAS_CMD_SLAM
#include "apps/slam_run.hpp"
#endif

namespace strux::apps {
namespace {

struct MapOptions {
  DatasetCliOptions data;  // --dataset, --frames, --stride, --intrinsics, --depth-scale
  std::string config_path;
  std::string poses = "gt";
  bool quiet = false;
  std::string out_dir;
  SegmenterOptions seg;
};

/// The pipeline sections of --config (a file made for `strux slam` may also hold slam: / orb:).
pipeline::PipelineConfig PipelineConfigOf(const std::string& path) {
#ifdef STRUX_HAS_CMD_SLAM
  return LoadSlamConfigs(path).pipeline;
#else
  return LoadPipelineConfig(path);
#endif
}

/// `--poses slam`: runs `strux slam` (without its own map) into the staging folder and prints
/// its summary (with the final paths) through `print` once the run is published. Returns the
/// trajectory it wrote.
std::string SlamPoses(const MapOptions& o, const OutputStaging& staging,
                      std::function<void(const OutputStaging&)>& print) {
#ifdef STRUX_HAS_CMD_SLAM
  const std::unique_ptr<io::Dataset> dataset =
      io::OpenDataset(o.data.dataset, ReaderOptions(o.data, /*load_color=*/true));
  SlamRunOptions run;
  run.sync = o.seg.sync;
  run.quiet = o.quiet;
  const SlamRunSummary sum = RunSlam(*dataset, SelectFrames(o.data, dataset->size()),
                                     LoadSlamConfigs(o.config_path), o.seg, run, staging.dir());
  print = [sum](const OutputStaging& s) { PrintSlamSummary(FinalPaths(sum, s)); };
  return sum.trajectory_path;
#else
  (void)o;
  (void)staging;
  (void)print;
  throw std::runtime_error("--poses slam: this strux was built without the SLAM (STRUX_WITH_SLAM)");
#endif
}

void RunMapCommand(MapOptions o) {
  if (o.seg.segmenter.empty()) o.seg.segmenter = "none";  // geometry only unless asked
  if (o.poses.empty())
    throw std::runtime_error("--poses: expected 'gt', 'slam' or a TUM trajectory file");
  const io::DatasetOptions dopt = ReaderOptions(o.data, o.seg.segmenter == "onnx");
  const pipeline::PipelineConfig cfg = PipelineConfigOf(o.config_path);
  // Every output (with --poses slam the SLAM's too) goes to a staging folder in DIR and is
  // published at the end, all together.
  OutputStaging staging(o.out_dir, AllOutputKinds(kPerFrameOutputs, kMapOutputs));
  std::function<void(const OutputStaging&)> print_slam = [](const OutputStaging&) {};
  if (o.poses == "slam") o.poses = SlamPoses(o, staging, print_slam);
  std::unique_ptr<io::Dataset> dataset = io::OpenDataset(o.data.dataset, dopt);
  if (o.poses != "gt") dataset = io::WithTrajectory(std::move(dataset), o.poses);
  const std::vector<size_t> selected = SelectFrames(o.data, dataset->size());
  io::CheckPoseCount(*dataset, selected.size());
  const MapRunSummary sum = RunMap(*dataset, selected, cfg, o.seg, staging.dir(), o.quiet);
  const CommitReport report = staging.Commit();
  if (o.quiet) return;
  print_slam(staging);
  PrintMapSummary(FinalPaths(sum, staging), report.Describe());
}

}  // namespace

void RegisterMap(CLI::App& app) {
  auto o = std::make_shared<MapOptions>();
  CLI::App* sub = app.add_subcommand(
      "map",
      "Map a posed sequence: building components associated over frames, rooms, corridors and "
      "doors; writes DIR/scene_graph.json, .graphml, map.ply, viewer.html, components.jsonl");
  AddDatasetOptions(sub, o->data);
  sub->add_option("--out", o->out_dir, "Output folder (created if needed)")->required();
  sub->add_option("--config", o->config_path,
                  "YAML pipeline config (sections as for detect, plus map: with observations:, "
                  "components:, rooms:, scene_graph:; keys = field names)");
  sub->add_option("--poses", o->poses,
                  "Camera poses: 'gt' (the dataset's ground truth), 'slam' (estimated by strux "
                  "slam, written to DIR/trajectory.txt) or a TUM trajectory file (timestamp tx "
                  "ty tz qx qy qz qw, camera-to-world)");
  sub->add_flag("--quiet", o->quiet, "No progress bar and no summary (warnings still shown)");
  AddSegmenterOptions(sub, o->seg);
  sub->callback([o]() { RunMapCommand(*o); });
}

}  // namespace strux::apps
