#pragma once
/// \file onnx_segmenter.hpp
/// The `onnx` segmentation backend: any semantic (or panoptic, exported as per-pixel class
/// logits or labels) model exported to ONNX, run with OpenCV dnn. Pre- and post-processing are
/// described by a small YAML next to the model (MODEL.yaml for MODEL.onnx), see
/// docs/segmentation.md:
///
///   input_width: 512          # network input size, pixels
///   input_height: 512
///   channel_order: rgb        # rgb | bgr: channel order the network expects
///   mean: [123.675, 116.28, 103.53]   # per channel (network order), 0..255 units
///   std: [58.395, 57.12, 57.375]      # x' = (x - mean) / std
///   output: logits            # logits (1 x C x h x w) | labels (1 x h x w or 1 x 1 x h x w)
///   num_classes: 150          # C (and the label range)
///   confidence: softmax       # softmax (max probability) | entropy (1 - H / log C)
///   classes: ade20k           # class map preset or YAML file (relative to MODEL.yaml)
///   input_name: ""            # optional: network input blob name
///   output_name: ""           # optional: output blob name (default: the last layer)

#include <array>
#include <memory>
#include <string>
#include <utility>

#include "strux/geometry/config.hpp"
#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::onnx {

/// Layout of the network's output.
enum class OutputKind { kLogits, kLabels };
/// How per-pixel confidence is computed from logits.
enum class ConfidenceKind { kSoftmax, kEntropy };

/// The contents of MODEL.yaml.
struct OnnxModelConfig {
  static constexpr int kMaxInputSidePx = 8192;     ///< Largest input_width / input_height accepted.
  int input_width = 512;                           ///< Network input width, pixels.
  int input_height = 512;                          ///< Network input height, pixels.
  std::string channel_order = "rgb";               ///< "rgb" or "bgr".
  std::array<double, 3> mean{0.0, 0.0, 0.0};       ///< Per-channel mean, 0..255 units.
  std::array<double, 3> std{255.0, 255.0, 255.0};  ///< Per-channel std, 0..255 units.
  OutputKind output = OutputKind::kLogits;         ///< Output layout.
  int num_classes = 0;                             ///< Classes of the output.
  ConfidenceKind confidence = ConfidenceKind::kSoftmax;  ///< Confidence measure.
  std::string classes = "ade20k";                        ///< Class map preset or file.
  std::string input_name;                                ///< Input blob name ("" = default).
  std::string output_name;                               ///< Output blob name ("" = default).

  /// Throws std::invalid_argument for a value outside its range.
  void Validate() const;
};

/// Reads MODEL.yaml. Throws io::InputError naming the file for a missing, non-regular or
/// malformed file (unknown or duplicate key, wrong type, value out of range).
OnnxModelConfig LoadOnnxModelConfig(const std::string& yaml_path);

/// LoadOnnxModelConfig on YAML `text`; `source` names it in errors.
OnnxModelConfig ParseOnnxModelConfig(const std::string& text, const std::string& source);

/// The YAML path that belongs to a model path (MODEL.onnx -> MODEL.yaml).
std::string ModelYamlPath(const std::string& model_path);

/// OpenCV-dnn segmenter. Loading runs one forward pass on a blank image to check the output
/// shape against the YAML.
class OnnxSegmenter final : public semantics::Segmenter {
 public:
  /// Loads `model_path` and its YAML (ModelYamlPath). Throws io::InputError naming the file for
  /// a missing or corrupt model, a bad YAML, or an output shape that does not match the YAML.
  explicit OnnxSegmenter(const std::string& model_path);
  ~OnnxSegmenter() override;
  /// Segments frame.color (RGB8) and returns labels/confidence at the size of frame.depth (or of
  /// the colour image when depth is empty): logits are resized bilinearly before the argmax,
  /// label outputs with nearest neighbour. Throws io::InputError for a frame without colour.
  semantics::LabelMap Segment(const RgbdFrame& frame) override;
  std::string Name() const override { return "onnx"; }

  const OnnxModelConfig& config() const { return config_; }
  /// The class map named by the YAML's `classes` (loaded relative to the YAML's folder).
  const semantics::ClassMap& class_map() const { return class_map_; }

 private:
  struct Impl;
  std::string model_path_;
  OnnxModelConfig config_;
  semantics::ClassMap class_map_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strux::onnx

namespace strux {
template <>
struct EnumNames<onnx::OutputKind> {
  static constexpr std::array<std::pair<onnx::OutputKind, const char*>, 2> kTable{
      {{onnx::OutputKind::kLogits, "logits"}, {onnx::OutputKind::kLabels, "labels"}}};
};
template <>
struct EnumNames<onnx::ConfidenceKind> {
  static constexpr std::array<std::pair<onnx::ConfidenceKind, const char*>, 2> kTable{
      {{onnx::ConfidenceKind::kSoftmax, "softmax"}, {onnx::ConfidenceKind::kEntropy, "entropy"}}};
};
}  // namespace strux
