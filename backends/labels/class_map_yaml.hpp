#pragma once
/// \file class_map_yaml.hpp
/// Class maps from presets or YAML files (the `--classes PRESET|FILE` option).
///
/// YAML keys (see docs/segmentation.md):
///   name: my-model        # optional, defaults to the file name
///   num_classes: 150      # ids 0 .. num_classes-1 are valid
///   wall: [0]             # ids meaning wall
///   floor: [3, 28]        # ids meaning floor
///   ceiling: [5]          # optional
///   ignore: [255]         # optional: ids meaning "no label"

#include <string>

#include "strux/semantics/class_map.hpp"

namespace strux::io {

/// A preset name (semantics::ClassMap::PresetNames) or the path of a YAML class map. Throws
/// io::InputError naming the file and the problem for a missing or malformed file, or an
/// invalid map.
semantics::ClassMap LoadClassMap(const std::string& preset_or_path);

/// The class map as YAML text, in the format LoadClassMap reads.
std::string ClassMapToYaml(const semantics::ClassMap& map);

/// Writes ClassMapToYaml(map) to `path`; throws io::InputError when it cannot be written.
void SaveClassMap(const semantics::ClassMap& map, const std::string& path);

}  // namespace strux::io
