#pragma once
/// \file components_writer.hpp
/// components.jsonl records and component masks (docs/formats.md, "strux detect --segmenter").
/// Uses only header-level types of strux::pipeline (FrameResult), so strux::io need not link it.

#include <nlohmann/json.hpp>
#include <string>

#include "strux/geometry/image.hpp"
#include "strux/pipeline/component_mask.hpp"
#include "strux/pipeline/pipeline.hpp"

namespace strux::io {

/// The components.jsonl record of one frame:
/// {"frame", "timestamp", "time_ms", "segment_ms", "stage_ms": {"detect", "semantic", "fusion",
///  "validation"}, "up_cam", "up_source",
///  "components": [{"id", "label", "normal", "d", "centroid", "inliers", "score"
///                  [, "normal_world", "d_world"]}],
///  "rejected": [{"normal", "d", "label", "reason"}]}.
/// Camera-frame geometry in metres; world fields only when the frame has a pose. "id" is the
/// component's value - 1 in the frame's mask. time_ms: the pipeline without the segmenter.
nlohmann::ordered_json ComponentsRecordJson(const pipeline::FrameResult& result);

/// The mask writer's raster (strux/pipeline/component_mask.hpp).
using pipeline::ComponentMask;

/// DIR/masks/<frame index, 6 digits>.png.
std::string ComponentMaskPath(const std::string& out_dir, size_t frame_index);

/// Writes `mask` as a 16-bit PNG (creating the folder). Throws InputError naming the file.
void WriteComponentMask(const std::string& path, const Image<uint16_t>& mask);

/// Reads a mask written by WriteComponentMask. Throws BadFrameError naming the file for a
/// missing or non-16-bit image.
Image<uint16_t> ReadComponentMask(const std::string& path);

}  // namespace strux::io
