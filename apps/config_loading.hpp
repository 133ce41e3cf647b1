#pragma once
/// \file config_loading.hpp
/// The --config loader of `strux detect` and `strux demo`: a pipeline YAML (or a legacy file of
/// detector fields) into the whole PipelineConfig. Apps-internal.

#include <string>
#include <vector>

#include "strux/pipeline/pipeline.hpp"

namespace strux::apps {

/// The stage sections a pipeline YAML may have at its top level: PipelineConfig's field names,
/// in their declaration order (sensor, detector, semantic, ...).
std::vector<std::string> PipelineSections();

/// Loads --config: a pipeline YAML (a map with any of the top-level sections of
/// PipelineSections(); keys = field names, see docs/cli.md) into the whole PipelineConfig, else
/// a legacy file with only detector fields at the top level into PipelineConfig::detector. An
/// empty path gives the defaults. Throws io::InputError naming the file, the key path and the
/// problem (unknown key, bad value, failed validation).
pipeline::PipelineConfig LoadPipelineConfig(const std::string& path);

}  // namespace strux::apps
