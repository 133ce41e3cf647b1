// libFuzzer target: pipeline YAML configs (--config), read as `strux detect` reads them: a
// pipeline file when a top-level key names a stage, else a legacy detector-only file.
#include <cstdint>

#include "fuzz/fuzz_util.hpp"
#include "io/config_yaml.hpp"
#include "strux/pipeline/pipeline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using strux::pipeline::PipelineConfig;
  try {
    const YAML::Node root = strux::io::ParseYamlText(strux::fuzz::Text(data, size), "fuzz.yaml");
    if (root.IsMap() && (root["detector"] || root["sensor"] || root["semantic"])) {
      (void)strux::io::ConfigFromYaml<PipelineConfig>(root, "fuzz.yaml");
    } else {
      (void)strux::io::ConfigFromYaml<strux::detection::PlaneDetectorConfig>(root, "fuzz.yaml");
    }
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
