#pragma once
/// \file segmenter.hpp
/// Stage 2a of the paper (Semantic Validator): the segmentation interface. A backend (ONNX
/// network, label images from disk, or none) turns a frame's colour image into a LabelMap. The
/// backends live at the edge (backends/onnx, backends/labels); the core only sees this interface.

#include <cstdint>
#include <string>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/image.hpp"

namespace strux::semantics {

/// Per-pixel segmentation of one frame, at the frame's resolution.
struct LabelMap {
  Image<uint16_t> labels;     ///< Class id per pixel (ids of the backend's class map).
  Image<float> confidence;    ///< Confidence per pixel in [0, 1]; same size as labels.
  Image<uint16_t> instances;  ///< Instance id per pixel (0 = none); empty when not available.

  /// True when no segmentation is available (the `none` backend).
  bool empty() const { return labels.empty(); }
};

/// A segmentation backend. Implementations may keep state (a network), so Segment is non-const;
/// the runtime calls one Segmenter from one thread at a time.
class Segmenter {
 public:
  virtual ~Segmenter() = default;
  /// Segments `frame.color` (RGB8). The result has the size of `frame.depth` (which the readers
  /// register to the colour image). `frame.color_name` identifies the frame for disk backends.
  /// Throws on bad input (the edge backends throw io::InputError naming the file).
  virtual LabelMap Segment(const RgbdFrame& frame) = 0;
  /// Short backend name for logs ("onnx", "labels", "none").
  virtual std::string Name() const = 0;
};

/// The `none` backend: no segmentation; the pipeline labels planes from geometry alone.
class NoSegmenter final : public Segmenter {
 public:
  /// Returns an empty LabelMap.
  LabelMap Segment(const RgbdFrame&) override { return {}; }
  std::string Name() const override { return "none"; }
};

}  // namespace strux::semantics
