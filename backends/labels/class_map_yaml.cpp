#include "backends/labels/class_map_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/errors.hpp"

namespace strux::io {
namespace {

std::vector<int> ReadIds(const YAML::Node& root, const char* key, const std::string& path) {
  std::vector<int> ids;
  const YAML::Node n = root[key];
  if (!n) return ids;
  if (n.IsScalar()) return {n.as<int>()};
  if (!n.IsSequence()) throw InputError(path, std::string("'") + key + "' must be a list of ids");
  for (const auto& e : n) ids.push_back(e.as<int>());
  return ids;
}

}  // namespace

semantics::ClassMap LoadClassMap(const std::string& preset_or_path) {
  for (const auto& name : semantics::ClassMap::PresetNames()) {
    if (name == preset_or_path) return semantics::ClassMap::Preset(name);
  }
  const std::string& path = preset_or_path;
  if (!std::filesystem::exists(path)) {
    std::string presets;
    for (const auto& n : semantics::ClassMap::PresetNames())
      presets += (presets.empty() ? "" : ", ") + n;
    throw InputError(path, "no such class map file (and not a preset: " + presets + ")");
  }
  semantics::ClassMap m;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) throw InputError(path, "a class map must be a YAML mapping");
    static const char* kKnown[] = {"name", "num_classes", "wall", "floor", "ceiling", "ignore"};
    for (const auto& kv : root) {
      const auto key = kv.first.as<std::string>();
      bool known = false;
      for (const char* k : kKnown) known |= key == k;
      if (!known) throw InputError(path, "unknown key '" + key + "'");
    }
    m.name = root["name"] ? root["name"].as<std::string>()
                          : std::filesystem::path(path).filename().string();
    if (!root["num_classes"]) throw InputError(path, "missing 'num_classes'");
    m.num_classes = root["num_classes"].as<int>();
    m.wall = ReadIds(root, "wall", path);
    m.floor = ReadIds(root, "floor", path);
    m.ceiling = ReadIds(root, "ceiling", path);
    m.ignore = ReadIds(root, "ignore", path);
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("malformed YAML: ") + e.what());
  }
  try {
    m.Validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(path, e.what());
  }
  return m;
}

std::string ClassMapToYaml(const semantics::ClassMap& map) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << map.name;
  out << YAML::Key << "num_classes" << YAML::Value << map.num_classes;
  for (const auto& [key, ids] : {std::pair<const char*, const std::vector<int>*>{"wall", &map.wall},
                                 {"floor", &map.floor},
                                 {"ceiling", &map.ceiling},
                                 {"ignore", &map.ignore}}) {
    out << YAML::Key << key << YAML::Value << YAML::Flow << *ids;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void SaveClassMap(const semantics::ClassMap& map, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path, "cannot open for writing");
  f << ClassMapToYaml(map);
  if (!f) throw InputError(path, "write failed");
}

}  // namespace strux::io
