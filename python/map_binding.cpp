/// \file map_binding.cpp
/// strux.Map: the building map (pipeline::BuildingMap) fed with FrameResults, and its scene
/// graph as the dict of scene_graph.json.
#include <pybind11/stl.h>

#include <mutex>

#include "io/scene_graph_io.hpp"
#include "python/arrays.hpp"
#include "python/results.hpp"
#include "strux/pipeline/building_map.hpp"

namespace strux::python {
namespace {

/// The map and sensor sections of `config` (a PipelineConfig or a MapConfig; None: defaults).
std::pair<pipeline::MapConfig, SensorConfig> MapConfigs(const py::handle& config) {
  if (config.is_none()) return {};
  if (py::isinstance<pipeline::PipelineConfig>(config)) {
    const auto& p = config.cast<const pipeline::PipelineConfig&>();
    return {p.map, p.sensor};
  }
  if (py::isinstance<pipeline::MapConfig>(config)) return {config.cast<pipeline::MapConfig>(), {}};
  throw py::type_error("config: expected a PipelineConfig, a MapConfig or None, got " +
                       DescribeObject(config));
}

/// A BuildingMap for Python; a mutex because the GIL is released while it works.
class PyMap {
 public:
  PyMap(const py::object& config, const py::object& gravity)
      : map_(MakeMap(MapConfigs(config), DirectionFromObject(gravity, "gravity"))) {}

  std::vector<int> Add(const FrameRecordPtr& record) {
    py::gil_scoped_release no_gil;
    std::lock_guard<std::mutex> lock(mutex_);
    return map_.Add(*record->frame, record->result);
  }

  /// scene_graph.json's document of the map so far.
  nlohmann::ordered_json SceneGraph() {
    py::gil_scoped_release no_gil;
    std::lock_guard<std::mutex> lock(mutex_);
    return io::SceneGraphJson(map_.BuildGraph());
  }

  void Write(const std::string& path) {
    py::gil_scoped_release no_gil;
    std::lock_guard<std::mutex> lock(mutex_);
    io::WriteSceneGraphJson(map_.BuildGraph(), path);
  }

  size_t frames_mapped() const { return map_.frames_mapped(); }
  size_t frames_unposed() const { return map_.frames_unposed(); }
  size_t components() const { return map_.map().components().size(); }

 private:
  /// Up is minus gravity, as `strux map` takes it.
  static pipeline::BuildingMap MakeMap(const std::pair<pipeline::MapConfig, SensorConfig>& cfg,
                                       const std::optional<Eigen::Vector3d>& gravity) {
    std::optional<Eigen::Vector3d> up;
    if (gravity) up = -*gravity;
    return pipeline::BuildingMap(cfg.first, cfg.second, up);
  }

  pipeline::BuildingMap map_;
  std::mutex mutex_;
};

}  // namespace

void BindMap(py::module_& m) {
  py::class_<PyMap>(m, "Map",
                    "The building map of one sequence (as `strux map` builds it): walls and "
                    "floors associated over frames, then rooms, corridors, doors and the 3D "
                    "scene graph on demand. Feed it the FrameResults of one Pipeline in frame "
                    "order; frames without a pose are counted and not mapped.")
      .def(py::init<const py::object&, const py::object&>(), py::arg("config") = py::none(),
           py::arg("gravity") = py::none(),
           "config: PipelineConfig (its map and sensor sections), MapConfig or None; gravity: "
           "unit gravity (x, y, z) in the world frame of the poses (Dataset.gravity), or None "
           "to take each frame's up.")
      .def("add", &PyMap::Add, py::arg("result"),
           "Adds one FrameResult (Pipeline.process). Returns, per component of the result, the "
           "id of the map component it created or grew (-1: none, or an unposed frame).")
      .def(
          "scene_graph",
          [](PyMap& map) {
            return py::module_::import("json").attr("loads")(map.SceneGraph().dump());
          },
          "The scene graph of the map so far, as the dict `strux map` writes to "
          "scene_graph.json (docs/formats.md). May be called repeatedly.")
      .def("write_scene_graph", &PyMap::Write, py::arg("path"),
           "Writes scene_graph.json to `path` (atomically; strux.InputError naming the file on "
           "failure).")
      .def_property_readonly("frames_mapped", &PyMap::frames_mapped, "Posed frames added.")
      .def_property_readonly("frames_unposed", &PyMap::frames_unposed,
                             "Frames added without a pose (not mapped).")
      .def("__len__", &PyMap::components, "Map components so far (before the final pass).")
      .def("__repr__", [](const PyMap& map) {
        return "<strux.Map: " + std::to_string(map.frames_mapped()) + " frames mapped, " +
               std::to_string(map.components()) + " components>";
      });
}

}  // namespace strux::python
