#pragma once
/// \file class_map.hpp
/// Which segmentation class ids are building classes (wall, floor, ceiling). Presets for common
/// label sets; user maps are loaded from YAML at the edge (backends/labels/class_map_yaml.hpp).

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "strux/geometry/config.hpp"

namespace strux::semantics {

/// Building-relevant meaning of a pixel's class id (the paper's class filtration Psi).
enum class SemanticClass : uint8_t {
  kNone = 0,     ///< No label (ignored id, no measurement, or no segmentation).
  kOther = 1,    ///< A labelled class that is not a building component (furniture, ...).
  kWall = 2,     ///< Wall.
  kFloor = 3,    ///< Floor / ground.
  kCeiling = 4,  ///< Ceiling (kept for later stages; not a component here).
};

/// Maps the class ids of one label set to SemanticClass.
struct ClassMap {
  std::string name = "custom";  ///< Preset or file name, for messages.
  int num_classes = 0;          ///< Valid ids are 0 .. num_classes-1.
  std::vector<int> wall;        ///< Ids meaning wall.
  std::vector<int> floor;       ///< Ids meaning floor.
  std::vector<int> ceiling;     ///< Ids meaning ceiling.
  std::vector<int> ignore;      ///< Ids meaning "no label" (e.g. 0 in NYU40, 255 void).

  /// Throws std::invalid_argument for num_classes <= 0 or ids outside [0, num_classes) or listed
  /// twice.
  void Validate() const;
  /// Lookup table id -> class, of size num_classes. Precondition: Validate() passes.
  std::vector<SemanticClass> Table() const;
  /// The class of `id`; throws std::out_of_range naming the map for id >= num_classes.
  SemanticClass Classify(int id) const;

  /// A built-in map: "ade20k", "coco-panoptic", "nyu40", "scannet-raw". Throws
  /// std::invalid_argument listing the presets for any other name.
  static ClassMap Preset(const std::string& preset_name);
  /// Names accepted by Preset().
  static std::vector<std::string> PresetNames();

  bool operator==(const ClassMap& o) const {
    return name == o.name && num_classes == o.num_classes && wall == o.wall && floor == o.floor &&
           ceiling == o.ceiling && ignore == o.ignore;
  }

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("name", self.name);
    v("num_classes", self.num_classes);
    v("wall", self.wall);
    v("floor", self.floor);
    v("ceiling", self.ceiling);
    v("ignore", self.ignore);
  }
};

}  // namespace strux::semantics

namespace strux {
template <>
struct EnumNames<semantics::SemanticClass> {
  static constexpr std::array<std::pair<semantics::SemanticClass, const char*>, 5> kTable{
      {{semantics::SemanticClass::kNone, "none"},
       {semantics::SemanticClass::kOther, "other"},
       {semantics::SemanticClass::kWall, "wall"},
       {semantics::SemanticClass::kFloor, "floor"},
       {semantics::SemanticClass::kCeiling, "ceiling"}}};
};
}  // namespace strux
