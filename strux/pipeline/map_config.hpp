#pragma once
/// \file map_config.hpp
/// Configuration of the building map built on top of the per-frame pipeline (YAML section
/// `map:` of a pipeline config): observations from a frame's result, association into map
/// components, rooms and corridors, and the scene graph.

#include <stdexcept>
#include <string>

#include "strux/mapping/component_map.hpp"
#include "strux/rooms/room_config.hpp"
#include "strux/scene_graph/scene_graph.hpp"

namespace strux::pipeline {

/// How a frame's result becomes map observations.
struct MapObservationConfig {
  int max_footprint_samples = 400;   ///< Inlier samples per piece for its footprint (evenly
                                     ///< thinned; the hull of 400 samples is within a cell).
  double visibility_cell_deg = 1.5;  ///< Cell of the coarse visibility grid, degrees of view.
  bool rejected_votes = true;        ///< Pass labelled rejected planes as label votes.

  /// Throws std::invalid_argument naming the field.
  void Validate() const {
    if (max_footprint_samples < 3 || max_footprint_samples > 100000)
      throw std::invalid_argument("observations.max_footprint_samples: must be in [3, 100000]");
    if (!(visibility_cell_deg > 0.05 && visibility_cell_deg <= 20.0))
      throw std::invalid_argument("observations.visibility_cell_deg: must be in (0.05, 20]");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("max_footprint_samples", self.max_footprint_samples);
    v("visibility_cell_deg", self.visibility_cell_deg);
    v("rejected_votes", self.rejected_votes);
  }
};

/// All settings of the building map.
struct MapConfig {
  MapObservationConfig observations;          ///< A frame's result -> map observations.
  mapping::ComponentMapConfig components;     ///< Association, segments, temporal evidence.
  rooms::RoomConfig rooms;                    ///< Rooms, corridors, doors, room-aware validation.
  scene_graph::SceneGraphConfig scene_graph;  ///< Storeys and keyframe containment.

  /// Validates every section; throws std::invalid_argument naming the section and field.
  void Validate() const {
    Section("observations", [&] { observations.Validate(); });
    Section("components", [&] { components.Validate(); });
    Section("rooms", [&] { rooms.Validate(); });
    Section("scene_graph", [&] { scene_graph.Validate(); });
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("observations", self.observations);
    v("components", self.components);
    v("rooms", self.rooms);
    v("scene_graph", self.scene_graph);
  }

 private:
  template <class F>
  static void Section(const char* name, F&& validate) {
    try {
      validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("map.") + name + ": " + e.what());
    }
  }
};

}  // namespace strux::pipeline
