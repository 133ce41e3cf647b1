/// \file cmd_map.cpp
/// strux map: the per-frame pipeline plus the building map over a posed sequence
/// (strux/pipeline/building_map.hpp), written as the 3D scene graph: DIR/scene_graph.json,
/// DIR/scene_graph.graphml, DIR/map.ply and DIR/viewer.html, next to the per-frame
/// components.jsonl (and planes.jsonl, masks/) of `strux detect --segmenter ...`.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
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
#include "apps/segmenter_factory.hpp"
#include "io/dataset.hpp"
#include "io/posed_dataset.hpp"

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

void RunMapCommand(MapOptions o) {
  if (o.seg.segmenter.empty()) o.seg.segmenter = "none";  // geometry only unless asked
  if (o.poses.empty()) throw std::runtime_error("--poses: expected 'gt' or a TUM trajectory file");
  const io::DatasetOptions dopt = ReaderOptions(o.data, o.seg.segmenter == "onnx");
  const pipeline::PipelineConfig cfg = LoadPipelineConfig(o.config_path);
  std::unique_ptr<io::Dataset> dataset = io::OpenDataset(o.data.dataset, dopt);
  if (o.poses != "gt") dataset = io::WithTrajectory(std::move(dataset), o.poses);
  const std::vector<size_t> selected = SelectFrames(o.data, dataset->size());
  io::CheckPoseCount(*dataset, selected.size());
  const MapRunSummary sum = RunMap(*dataset, selected, cfg, o.seg, o.out_dir, o.quiet);
  if (!o.quiet) PrintMapSummary(sum);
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
                  "Camera poses: 'gt' (the dataset's ground truth) or a TUM trajectory file "
                  "(timestamp tx ty tz qx qy qz qw, camera-to-world)");
  sub->add_flag("--quiet", o->quiet, "No progress bar and no summary (warnings still shown)");
  AddSegmenterOptions(sub, o->seg);
  sub->callback([o]() { RunMapCommand(*o); });
}

}  // namespace strux::apps
