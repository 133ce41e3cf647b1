#pragma once
/// \file labels_segmenter.hpp
/// The `labels` segmentation backend: label images from disk (ScanNet label-filt, strux synth
/// label/ or label_pred/), matched to frames by the colour image's file name.

#include <string>

#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::io {

/// Where the label images are and how to check them.
struct LabelsSegmenterConfig {
  std::string labels_dir;       ///< Label images (8- or 16-bit single-channel PNG), required.
  std::string confidence_dir;   ///< Optional: 8-bit confidence images, 255 = certain.
  std::string instances_dir;    ///< Optional: 16-bit (or 8-bit) instance images, 0 = none.
  int num_classes = 0;          ///< Ids >= this are an error naming the file (0: no check).
  std::string class_map_name;   ///< For messages.
  bool resize_nearest = false;  ///< Resize mis-sized label images (nearest) instead of failing.
};

/// Reads DIR/<colour file name> or DIR/<colour file stem>.png per frame.
class LabelsSegmenter final : public semantics::Segmenter {
 public:
  /// Throws io::InputError when a folder does not exist.
  explicit LabelsSegmenter(LabelsSegmenterConfig config);
  /// The frame's label map at the size of frame.depth (or frame.color when depth is empty).
  /// Throws io::BadFrameError naming the file for a missing, undecodable, mis-typed or
  /// mis-sized label, confidence or instance image or a class id outside the class map (the
  /// runs skip such a frame with a warning, as a bad depth frame), and io::InputError for a
  /// frame without a colour file name (no frame of the dataset can be matched).
  semantics::LabelMap Segment(const RgbdFrame& frame) override;
  std::string Name() const override { return "labels"; }

  /// The label image path used for a colour file name (the first candidate that exists, else
  /// the stem + ".png" candidate).
  std::string LabelPath(const std::string& dir, const std::string& color_name) const;

 private:
  LabelsSegmenterConfig config_;
};

}  // namespace strux::io
