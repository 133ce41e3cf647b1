#pragma once
/// \file segmenter_factory.hpp
/// The segmentation options of `strux detect` (--segmenter onnx|labels|none, --model, --classes,
/// --labels, --confidence, --instances, --gravity, --camera-height, --no-masks, --sync) and the
/// factory that builds the Segmenter and class map they ask for. Apps-internal: shared by
/// apps/cmd_detect.cpp and apps/cmd_demo.cpp (the demo runs `strux detect --segmenter labels`).

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::apps {

/// Command-line options of the semantic pipeline.
struct SegmenterOptions {
  std::string segmenter;       ///< "", "onnx", "labels" or "none" ("" = planes only).
  std::string model;           ///< --model MODEL.onnx (onnx).
  std::string classes;         ///< --classes PRESET|FILE.
  std::string labels_dir;      ///< --labels DIR (labels).
  std::string confidence_dir;  ///< --confidence DIR (labels).
  std::string instances_dir;   ///< --instances DIR (labels).
  std::string gravity;         ///< --gravity x,y,z (world frame).
  double camera_height_m = 0;  ///< --camera-height metres.
  bool no_masks = false;       ///< --no-masks.
  bool sync = false;           ///< --sync: single-threaded runtime.
};

/// Adds the segmentation options to `sub`, stored into `o` (which must outlive parsing).
void AddSegmenterOptions(CLI::App* sub, SegmenterOptions& o);

/// The segmenter and class map the options ask for.
struct SegmenterSetup {
  std::unique_ptr<semantics::Segmenter> segmenter;  ///< nullptr for none.
  semantics::ClassMap class_map;                    ///< Class map of its labels.
};

/// Builds the segmenter of `o.segmenter`: "onnx", "labels" or "none" (no segmenter, geometry
/// only), with its class map (--classes, else the model's, else nyu40). Throws
/// std::runtime_error naming the option for any other name and for a missing or contradictory
/// option (--segmenter onnx without --model, --labels without --segmenter labels, ...), and
/// io::InputError naming the file for an unreadable model, class map or label folder.
SegmenterSetup MakeSegmenter(const SegmenterOptions& o);

}  // namespace strux::apps
