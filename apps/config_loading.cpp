/// \file config_loading.cpp
/// LoadPipelineConfig: tells a pipeline YAML from a legacy detector-only file by its top-level
/// keys and reads it through io/config_yaml.hpp.
#include "apps/config_loading.hpp"

#include "io/config_yaml.hpp"

namespace strux::apps {
namespace {

/// Collects the field names of a config (VisitFields visitor).
struct FieldNames {
  std::vector<std::string> names;
  template <class F>
  void operator()(const char* name, F&) {
    names.emplace_back(name);
  }
};

}  // namespace

std::vector<std::string> PipelineSections() {
  FieldNames names;
  pipeline::PipelineConfig cfg;
  pipeline::PipelineConfig::VisitFields(cfg, names);
  return names.names;
}

pipeline::PipelineConfig LoadPipelineConfig(const std::string& path) {
  pipeline::PipelineConfig cfg;
  if (path.empty()) return cfg;
  const YAML::Node root = io::LoadYamlFile(path);
  bool is_pipeline = false;
  if (root.IsMap()) {
    for (const auto& k : PipelineSections()) is_pipeline |= static_cast<bool>(root[k]);
  }
  if (is_pipeline) return io::ConfigFromYaml<pipeline::PipelineConfig>(root, path);
  cfg.detector = io::ConfigFromYaml<detection::PlaneDetectorConfig>(root, path);
  return cfg;
}

}  // namespace strux::apps
