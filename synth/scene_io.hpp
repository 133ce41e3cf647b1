#pragma once
/// \file scene_io.hpp
/// Scene descriptions as YAML (JSON is accepted too, being YAML): parsing with errors that name
/// the file and the problem, and dumping (`strux synth --preset NAME --dump-scene`).
/// Schema: docs/formats.md, "Scene descriptions". Target strux::synth_io.

#include <string>

#include "synth/scene.hpp"

namespace strux::synth {

/// Parses a scene description from YAML/JSON `text`; `source` names it in errors. Throws
/// io::InputError (source + problem, with the line when known) for malformed text, unknown keys,
/// wrong types, and for descriptions that fail ValidateSceneDescription.
SceneDescription ParseSceneDescription(const std::string& text, const std::string& source);

/// Reads and parses the file at `path` (throws io::InputError, also for a missing file).
SceneDescription LoadSceneDescription(const std::string& path);

/// The description as YAML that ParseSceneDescription reads back to the same description.
std::string DumpSceneDescription(const SceneDescription& desc);

}  // namespace strux::synth
