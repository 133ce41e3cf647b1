#pragma once
/// \file ground_truth_io.hpp
/// Reading and writing the ground truth of a `strux synth` sequence: scene.json
/// (docs/formats.md) and the per-frame label / instance images (target strux::synth_io).

#include <string>

#include "strux/geometry/image.hpp"
#include "synth/ground_truth.hpp"

namespace strux::synth {

/// Serializes `scene` as scene.json text (docs/formats.md, "format": "strux-synth-scene").
std::string GroundTruthSceneToJson(const GroundTruthScene& scene);

/// Parses scene.json text; `source` names the file in error messages. Throws io::InputError
/// naming the source and the problem for malformed JSON, a wrong format tag or bad ids.
GroundTruthScene GroundTruthSceneFromJson(const std::string& text, const std::string& source);

/// Reads `path` (a scene.json file). Throws io::InputError for a missing or malformed file.
GroundTruthScene LoadGroundTruthScene(const std::string& path);

/// Writes `scene` to `path`. Throws io::InputError when the file cannot be written.
void WriteGroundTruthScene(const GroundTruthScene& scene, const std::string& path);

/// Path of the ground-truth image of kind `kind` ("label", "instance", "label_pred",
/// "confidence") for the colour image `color_name` (e.g. "rgb/1000.000000.png") in the
/// sequence folder `dir`: DIR/KIND/<basename of color_name>.
std::string GroundTruthImagePath(const std::string& dir, const std::string& kind,
                                 const std::string& color_name);

/// Reads a 16-bit instance image. Throws io::BadFrameError for a missing file or wrong type.
Image<uint16_t> ReadInstanceImage(const std::string& path);

/// Reads an 8-bit label (or confidence) image. Throws io::BadFrameError for a missing file or
/// wrong type.
Image<uint8_t> ReadLabelImage(const std::string& path);

}  // namespace strux::synth
