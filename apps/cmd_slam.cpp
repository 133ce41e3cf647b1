/// \file cmd_slam.cpp
/// strux slam: RGB-D keyframe SLAM with building-component constraints (apps/slam_run.hpp),
/// then the building map and 3D scene graph on the estimated poses (as `strux map --poses
/// DIR/trajectory.txt` would make them).
#include <CLI/CLI.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "apps/commands.hpp"
#include "apps/map_run.hpp"
#include "apps/option_parsing.hpp"
#include "apps/output_staging.hpp"
#include "apps/segmenter_factory.hpp"
#include "apps/slam_run.hpp"
#include "io/posed_dataset.hpp"

namespace strux::apps {
namespace {

struct SlamOptions {
  DatasetCliOptions data;  // --dataset, --frames, --stride, --intrinsics, --depth-scale
  std::string config_path;
  std::string constraints = "on";
  bool no_map = false;
  bool quiet = false;
  std::string out_dir;
  SegmenterOptions seg;
};

void RunSlamCommand(SlamOptions o) {
  if (o.seg.segmenter.empty()) o.seg.segmenter = "none";
  if (o.constraints != "on" && o.constraints != "off")
    throw std::runtime_error("--constraints: expected 'on' or 'off', got '" + o.constraints + "'");
  const SlamConfigs cfg = LoadSlamConfigs(o.config_path);
  const io::DatasetOptions dopt = ReaderOptions(o.data, /*load_color=*/true);
  const std::unique_ptr<io::Dataset> dataset = io::OpenDataset(o.data.dataset, dopt);
  const std::vector<size_t> selected = SelectFrames(o.data, dataset->size());
  SlamRunOptions run;
  run.constraints = o.constraints == "on";
  run.sync = o.seg.sync;
  run.quiet = o.quiet;
  // The trajectory files and the map go to a staging folder in DIR, published together at the
  // end; a --no-map run removes an earlier map (it was built on the earlier trajectory).
  OutputStaging staging(o.out_dir, AllOutputKinds(kSlamOutputs, kPerFrameOutputs, kMapOutputs));
  const SlamRunSummary sum = RunSlam(*dataset, selected, cfg, o.seg, run, staging.dir());
  if (o.no_map) {
    const CommitReport report = staging.Commit();
    if (!o.quiet) PrintSlamSummary(FinalPaths(sum, staging), report.Describe());
    return;
  }
  std::unique_ptr<io::Dataset> posed =
      io::WithTrajectory(io::OpenDataset(o.data.dataset, dopt), sum.trajectory_path);
  const MapRunSummary map = RunMap(*posed, selected, cfg.pipeline, o.seg, staging.dir(), o.quiet);
  const CommitReport report = staging.Commit();
  if (o.quiet) return;
  PrintSlamSummary(FinalPaths(sum, staging));
  PrintMapSummary(FinalPaths(map, staging), report.Describe());
}

}  // namespace

void RegisterSlam(CLI::App& app) {
  auto o = std::make_shared<SlamOptions>();
  CLI::App* sub = app.add_subcommand(
      "slam",
      "RGB-D keyframe SLAM with wall and floor constraints; writes DIR/trajectory.txt (TUM), "
      "keyframes.txt, tracking.txt, then the map and scene graph on the estimated poses");
  AddDatasetOptions(sub, o->data);
  sub->add_option("--out", o->out_dir, "Output folder (created if needed)")->required();
  sub->add_option("--config", o->config_path,
                  "YAML config: the pipeline's sections plus slam: (tracking:, local_mapping:, "
                  "...) and orb:; keys = field names");
  sub->add_option("--constraints", o->constraints,
                  "Building-component constraints in the bundle adjustments: on or off")
      ->capture_default_str();
  sub->add_flag("--no-map", o->no_map, "Do not build the map and scene graph afterwards");
  sub->add_flag("--quiet", o->quiet, "No progress bar and no summary (warnings still shown)");
  AddSegmenterOptions(sub, o->seg);
  sub->callback([o]() { RunSlamCommand(*o); });
}

}  // namespace strux::apps
