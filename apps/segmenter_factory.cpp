/// \file segmenter_factory.cpp
/// AddSegmenterOptions and MakeSegmenter (the onnx backend only when strux::onnx is built).
#include "apps/segmenter_factory.hpp"

#include <stdexcept>
#include <utility>

#include "apps/option_parsing.hpp"
#include "backends/labels/class_map_yaml.hpp"
#include "backends/labels/labels_segmenter.hpp"
#ifdef STRUX_HAS_ONNX_BACKEND
#include "backends/onnx/onnx_segmenter.hpp"
#endif

namespace strux::apps {
namespace {

/// --segmenter onnx: the model with its own class map unless --classes overrides it.
SegmenterSetup MakeOnnxSegmenter(const SegmenterOptions& o) {
#ifdef STRUX_HAS_ONNX_BACKEND
  SegmenterSetup s;
  if (o.model.empty()) throw std::runtime_error("--segmenter onnx needs --model MODEL.onnx");
  auto onnx = std::make_unique<onnx::OnnxSegmenter>(o.model);
  s.class_map = o.classes.empty() ? onnx->class_map() : io::LoadClassMap(o.classes);
  if (s.class_map.num_classes != onnx->config().num_classes)
    throw std::runtime_error("--classes '" + o.classes + "' has " +
                             std::to_string(s.class_map.num_classes) + " classes, the model " +
                             std::to_string(onnx->config().num_classes));
  s.segmenter = std::move(onnx);
  return s;
#else
  (void)o;
  throw std::runtime_error("strux was built without the ONNX backend (STRUX_WITH_ONNX=OFF)");
#endif
}

/// --segmenter labels: label (+ confidence, instance) images from disk, nyu40 by default.
SegmenterSetup MakeLabelsSegmenter(const SegmenterOptions& o) {
  SegmenterSetup s;
  if (o.labels_dir.empty()) throw std::runtime_error("--segmenter labels needs --labels DIR");
  s.class_map = io::LoadClassMap(o.classes.empty() ? "nyu40" : o.classes);
  io::LabelsSegmenterConfig c;
  c.labels_dir = o.labels_dir;
  c.confidence_dir = o.confidence_dir;
  c.instances_dir = o.instances_dir;
  c.num_classes = s.class_map.num_classes;
  c.class_map_name = s.class_map.name;
  s.segmenter = std::make_unique<io::LabelsSegmenter>(c);
  return s;
}

}  // namespace

void AddSegmenterOptions(CLI::App* sub, SegmenterOptions& o) {
  sub->add_option("--segmenter", o.segmenter,
                  "Building components too: onnx (network), labels (images from disk) or none "
                  "(geometry only); writes DIR/components.jsonl and DIR/masks/")
      ->check(CLI::IsMember({"onnx", "labels", "none"}));
  sub->add_option("--model", o.model, "ONNX model (MODEL.yaml beside it), for --segmenter onnx");
  sub->add_option("--classes", o.classes,
                  "Class map: ade20k, coco-panoptic, nyu40, scannet-raw or a YAML file "
                  "(default: the model's; nyu40 for labels)");
  sub->add_option("--labels", o.labels_dir, "Label image folder, for --segmenter labels");
  sub->add_option("--confidence", o.confidence_dir, "8-bit confidence image folder (labels)");
  sub->add_option("--instances", o.instances_dir, "16-bit instance image folder (labels)");
  sub->add_option("--gravity", o.gravity,
                  "Gravity direction x,y,z in the world frame of the poses (camera frame for "
                  "unposed frames); default: the dataset's, else estimated per frame");
  sub->add_option("--camera-height", o.camera_height_m,
                  "Camera height above the floor, metres (default: lowest floor seen)")
      ->check(FiniteAbove(0.0));
  sub->add_flag("--no-masks", o.no_masks, "Do not write DIR/masks/<frame>.png");
  sub->add_flag("--sync", o.sync, "Run the stages on one thread (same output, slower)");
}

SegmenterSetup MakeSegmenter(const SegmenterOptions& o) {
  SegmenterSetup s;
  if (o.segmenter == "onnx") {
    s = MakeOnnxSegmenter(o);
  } else if (o.segmenter == "labels") {
    s = MakeLabelsSegmenter(o);
  } else if (o.segmenter == "none") {
    s.class_map = io::LoadClassMap(o.classes.empty() ? "nyu40" : o.classes);
  } else {
    throw std::runtime_error("--segmenter '" + o.segmenter + "': expected onnx, labels or none");
  }
  if (o.segmenter != "onnx" && !o.model.empty())
    throw std::runtime_error("--model is only used with --segmenter onnx");
  if (o.segmenter != "labels" && !o.labels_dir.empty())
    throw std::runtime_error("--labels is only used with --segmenter labels");
  return s;
}

}  // namespace strux::apps
