#pragma once
/// \file map_run.hpp
/// The run of `strux map` (and of `strux demo`'s map): the components run of `strux detect`
/// with the building map as one more result sink, then the scene graph and its exports
/// (scene_graph.json, scene_graph.graphml, map.ply, viewer.html). The commands give it their
/// staging folder (apps/output_staging.hpp) as DIR. Apps-internal.

#include <cstddef>
#include <string>
#include <vector>

#include "apps/components_run.hpp"
#include "apps/segmenter_factory.hpp"
#include "io/dataset.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/scene_graph/scene_graph.hpp"

namespace strux::apps {

/// What RunMap did.
struct MapRunSummary {
  ComponentsRunSummary run;        ///< The per-frame pipeline's run.
  size_t frames_mapped = 0;        ///< Posed frames added to the map.
  size_t frames_unposed = 0;       ///< Processed frames without a pose (not mapped).
  scene_graph::GraphCounts nodes;  ///< Nodes and edges of the scene graph.
  int walls = 0, floors = 0;       ///< Components of the graph.
  int rooms = 0, corridors = 0;    ///< Spaces of the graph.
  double median_map_ms = 0.0;      ///< Median time of adding a frame to the map.
  double graph_ms = 0.0;           ///< Time of the final layout and scene graph.
  std::string scene_graph_path, graphml_path, ply_path, viewer_path;  ///< Files written.
};

/// Runs the pipeline over the `selected` frames of `dataset` with the building map (posed
/// frames only; the others are counted and reported in one warning), then writes
/// DIR/scene_graph.json, DIR/scene_graph.graphml, DIR/map.ply and DIR/viewer.html (each
/// all-or-nothing) next to the outputs of RunComponentsDetect. Up is minus the gravity of
/// `o.gravity` or of the dataset, else estimated per frame. A sequence without any posed
/// frame gives an empty, valid graph and a warning. Throws as RunComponentsDetect does, and
/// Interrupted (apps/run_interrupt.hpp) after a signal.
MapRunSummary RunMap(const io::Dataset& dataset, const std::vector<size_t>& selected,
                     const pipeline::PipelineConfig& cfg, const SegmenterOptions& o,
                     const std::string& out_dir, bool quiet);

/// `sum` with its file paths in `staging`'s folder replaced by their final paths.
MapRunSummary FinalPaths(MapRunSummary sum, const OutputStaging& staging);

/// Prints the summary of `strux map` on stdout (components, rooms, corridors, doors, ms per
/// frame per stage, files); `note` (e.g. CommitReport::Describe()) ends the files line.
void PrintMapSummary(const MapRunSummary& sum, const std::string& note = "");

}  // namespace strux::apps
