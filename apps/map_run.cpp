/// \file map_run.cpp
/// RunMap: the components run with a BuildingMap sink, then the scene graph and its files.
#include "apps/map_run.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "apps/detect_io.hpp"
#include "apps/option_parsing.hpp"
#include "apps/run_interrupt.hpp"
#include "io/scene_graph_io.hpp"
#include "io/viewer_html.hpp"
#include "strux/pipeline/building_map.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;

/// Feeds every result to the map (the runtime delivers them in frame order on one thread).
class MapSink final : public pipeline::ResultSink {
 public:
  explicit MapSink(pipeline::BuildingMap& map) : map_(map) {}
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) override {
    map_.Add(frame, result);
  }

 private:
  pipeline::BuildingMap& map_;
};

/// Writes the four exports of `graph` into `out_dir`.
void WriteExports(const scene_graph::SceneGraph& graph, const pipeline::BuildingMap& map,
                  const std::string& title, const std::string& out_dir, MapRunSummary& sum) {
  const fs::path dir(out_dir);
  sum.scene_graph_path = (dir / "scene_graph.json").string();
  sum.graphml_path = (dir / "scene_graph.graphml").string();
  sum.ply_path = (dir / "map.ply").string();
  sum.viewer_path = (dir / "viewer.html").string();
  io::WriteSceneGraphJson(graph, sum.scene_graph_path);
  io::WriteSceneGraphGraphml(graph, sum.graphml_path);
  io::WriteMapPly(graph, sum.ply_path);
  io::WriteViewerHtml(graph, map.trajectory(), sum.viewer_path, title);
}

/// Fills the graph's counts into `sum`.
void CountGraph(const scene_graph::SceneGraph& graph, MapRunSummary& sum) {
  sum.nodes = scene_graph::CountNodes(graph);
  for (const auto& c : graph.components) {
    sum.walls += c.label == semantics::SemanticClass::kWall;
    sum.floors += c.label == semantics::SemanticClass::kFloor;
  }
  for (const auto& r : graph.rooms) {
    sum.rooms += r.type == mapping::SpaceType::kRoom;
    sum.corridors += r.type == mapping::SpaceType::kCorridor;
  }
}

}  // namespace

MapRunSummary RunMap(const io::Dataset& dataset, const std::vector<size_t>& selected,
                     const pipeline::PipelineConfig& cfg, const SegmenterOptions& o,
                     const std::string& out_dir, bool quiet) {
  const std::optional<Eigen::Vector3d> gravity =
      o.gravity.empty() ? dataset.GravityWorld() : std::optional(ParseGravity(o.gravity));
  std::optional<Eigen::Vector3d> up;
  if (gravity) up = -gravity->normalized();
  pipeline::BuildingMap map(cfg.map, cfg.sensor, up);
  MapSink sink(map);
  MapRunSummary sum;
  sum.run = RunComponentsDetect(dataset, selected, cfg, o, out_dir, quiet, {&sink});
  sum.frames_mapped = map.frames_mapped();
  sum.frames_unposed = map.frames_unposed();
  if (sum.frames_unposed > 0) {
    std::fprintf(stderr,
                 "strux map: warning: %zu of %zu processed frames have no pose and were not "
                 "mapped%s\n",
                 sum.frames_unposed, sum.frames_unposed + sum.frames_mapped,
                 sum.frames_mapped == 0 ? " (the map is empty)" : "");
  }
  sum.median_map_ms = MedianOf(map.add_ms());
  ThrowIfInterrupted();
  const auto t0 = std::chrono::steady_clock::now();
  const scene_graph::SceneGraph graph = map.BuildGraph();
  sum.graph_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  CountGraph(graph, sum);
  ThrowIfInterrupted();
  WriteExports(graph, map, "strux map: " + dataset.Describe(), out_dir, sum);
  return sum;
}

MapRunSummary FinalPaths(MapRunSummary sum, const OutputStaging& staging) {
  sum.run = FinalPaths(std::move(sum.run), staging);
  for (std::string* p : {&sum.scene_graph_path, &sum.graphml_path, &sum.ply_path, &sum.viewer_path})
    *p = staging.Final(*p);
  return sum;
}

void PrintMapSummary(const MapRunSummary& sum, const std::string& note) {
  std::printf(
      "strux map: %zu frames mapped (%zu without pose, %zu skipped); %d walls + %d floors, %d "
      "rooms, %d corridors, %d doors, %d keyframes, %d storeys\n",
      sum.frames_mapped, sum.frames_unposed, sum.run.skipped, sum.walls, sum.floors, sum.rooms,
      sum.corridors, sum.nodes.door, sum.nodes.keyframe, sum.nodes.storey);
  std::printf(
      "  median ms/frame: pipeline %.2f (without segmenter), segmenter %.2f, mapping %.3f; "
      "rooms + scene graph %.1f ms once; %.1f frames/s end-to-end\n",
      sum.run.median_pipeline_ms, sum.run.median_segment_ms, sum.median_map_ms, sum.graph_ms,
      sum.run.wall_s > 0 ? sum.run.frames / sum.run.wall_s : 0.0);
  std::printf("  -> %s, %s, %s, %s, %s%s\n", sum.scene_graph_path.c_str(), sum.graphml_path.c_str(),
              sum.ply_path.c_str(), sum.viewer_path.c_str(), sum.run.components_path.c_str(),
              note.c_str());
}

}  // namespace strux::apps
