#include "strux/semantics/class_map.hpp"

#include <stdexcept>

namespace strux::semantics {
namespace {

void CheckIds(const ClassMap& m, const std::vector<int>& ids, const char* what,
              std::vector<int>& seen) {
  for (const int id : ids) {
    if (id < 0 || id >= m.num_classes) {
      throw std::invalid_argument("class map '" + m.name + "': " + what + " id " +
                                  std::to_string(id) + " is outside 0.." +
                                  std::to_string(m.num_classes - 1));
    }
    if (seen[static_cast<size_t>(id)]) {
      throw std::invalid_argument("class map '" + m.name + "': id " + std::to_string(id) +
                                  " is listed twice");
    }
    seen[static_cast<size_t>(id)] = 1;
  }
}

}  // namespace

void ClassMap::Validate() const {
  if (num_classes <= 0 || num_classes > 65536) {
    throw std::invalid_argument("class map '" + name + "': num_classes must be in 1..65536, got " +
                                std::to_string(num_classes));
  }
  std::vector<int> seen(static_cast<size_t>(num_classes), 0);
  CheckIds(*this, wall, "wall", seen);
  CheckIds(*this, floor, "floor", seen);
  CheckIds(*this, ceiling, "ceiling", seen);
  CheckIds(*this, ignore, "ignore", seen);
}

std::vector<SemanticClass> ClassMap::Table() const {
  std::vector<SemanticClass> table(static_cast<size_t>(num_classes), SemanticClass::kOther);
  for (const int id : wall) table[static_cast<size_t>(id)] = SemanticClass::kWall;
  for (const int id : floor) table[static_cast<size_t>(id)] = SemanticClass::kFloor;
  for (const int id : ceiling) table[static_cast<size_t>(id)] = SemanticClass::kCeiling;
  for (const int id : ignore) table[static_cast<size_t>(id)] = SemanticClass::kNone;
  return table;
}

SemanticClass ClassMap::Classify(int id) const {
  if (id < 0 || id >= num_classes) {
    throw std::out_of_range("class id " + std::to_string(id) + " is outside class map '" + name +
                            "' (ids 0.." + std::to_string(num_classes - 1) + ")");
  }
  for (const int w : wall)
    if (w == id) return SemanticClass::kWall;
  for (const int f : floor)
    if (f == id) return SemanticClass::kFloor;
  for (const int c : ceiling)
    if (c == id) return SemanticClass::kCeiling;
  for (const int i : ignore)
    if (i == id) return SemanticClass::kNone;
  return SemanticClass::kOther;
}

std::vector<std::string> ClassMap::PresetNames() {
  return {"ade20k", "coco-panoptic", "nyu40", "scannet-raw"};
}

ClassMap ClassMap::Preset(const std::string& preset_name) {
  ClassMap m;
  m.name = preset_name;
  if (preset_name == "ade20k") {
    // ADE20K SceneParsing, 150 classes, 0-based (as SegFormer / Mask2Former export them).
    m.num_classes = 150;
    m.wall = {0};
    m.floor = {3};
    m.ceiling = {5};
  } else if (preset_name == "coco-panoptic") {
    // COCO panoptic, 133 contiguous 0-based ids (80 things, then 53 stuff classes), as
    // detectron2 / Mask2Former predict them: wall-brick 109, wall-stone 110, wall-tile 111,
    // wall-wood 112, wall-other-merged 131; floor-wood 87, floor-other-merged 122;
    // ceiling-merged 118.
    m.num_classes = 133;
    m.wall = {109, 110, 111, 112, 131};
    m.floor = {87, 122};
    m.ceiling = {118};
  } else if (preset_name == "nyu40") {
    // NYU Depth v2 40-class set (ScanNet label-filt converted, strux synth): 0 = unlabelled.
    m.num_classes = 41;
    m.wall = {1};
    m.floor = {2};
    m.ceiling = {22};
    m.ignore = {0};
  } else if (preset_name == "scannet-raw") {
    // ScanNet raw category ids (scannetv2-labels.combined.tsv "id"): wall 1, floor 3,
    // ceiling 41; 0 = unannotated.
    m.num_classes = 1358;
    m.wall = {1};
    m.floor = {3};
    m.ceiling = {41};
    m.ignore = {0};
  } else {
    std::string valid;
    for (const auto& n : PresetNames()) valid += (valid.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown class map preset '" + preset_name +
                                "' (presets: " + valid + ", or a YAML file)");
  }
  m.Validate();
  return m;
}

}  // namespace strux::semantics
