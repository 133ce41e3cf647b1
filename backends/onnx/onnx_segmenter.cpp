#include "backends/onnx/onnx_segmenter.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "backends/labels/class_map_yaml.hpp"
#include "io/config_yaml.hpp"
#include "io/errors.hpp"

namespace strux::onnx {
namespace {

namespace fs = std::filesystem;

std::string ShapeString(const cv::Mat& m) {
  std::string s = "[";
  for (int i = 0; i < m.dims; ++i) s += (i ? "," : "") + std::to_string(m.size[i]);
  return s + "]";
}

}  // namespace

struct OnnxSegmenter::Impl {
  cv::dnn::Net net;
};

void OnnxModelConfig::Validate() const {
  // The segmenter allocates input-sized blobs (and runs a forward pass) at load: an absurd size
  // must fail here with a message, not as std::bad_alloc.
  if (input_width <= 0 || input_height <= 0 || input_width > kMaxInputSidePx ||
      input_height > kMaxInputSidePx) {
    throw std::invalid_argument("input_width and input_height must be in 1.." +
                                std::to_string(kMaxInputSidePx) + ", got " +
                                std::to_string(input_width) + "x" + std::to_string(input_height));
  }
  if (channel_order != "rgb" && channel_order != "bgr")
    throw std::invalid_argument("channel_order must be rgb or bgr, got '" + channel_order + "'");
  for (const double m : mean)
    if (!std::isfinite(m)) throw std::invalid_argument("mean values must be finite");
  for (const double s : std)
    if (!(s > 0.0) || !std::isfinite(s))
      throw std::invalid_argument("std values must be finite and > 0");
  if (num_classes <= 0 || num_classes > 65536)
    throw std::invalid_argument("num_classes must be in 1..65536, got " +
                                std::to_string(num_classes));
}

std::string ModelYamlPath(const std::string& model_path) {
  return fs::path(model_path).replace_extension(".yaml").string();
}

namespace {

/// The value of `key` converted to T, or InputError naming the source, line and key.
template <typename T>
T As(const YAML::Node& v, const std::string& key, const std::string& source, const char* what) {
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    const int line = v.Mark().line;
    const std::string found = v.IsScalar()     ? "'" + v.Scalar() + "'"
                              : v.IsMap()      ? std::string("a map")
                              : v.IsSequence() ? std::string("a list")
                                               : std::string("nothing");
    throw io::InputError(source, (line >= 0 ? "line " + std::to_string(line + 1) + ": " : "") +
                                     "key '" + key + "': expected " + what + ", got " + found);
  }
}

/// Sets the field of `c` named `key` from `v`; false for an unknown key.
bool SetField(OnnxModelConfig& c, const std::string& key, const YAML::Node& v,
              const std::string& source) {
  if (key == "input_width") {
    c.input_width = As<int>(v, key, source, "an integer");
  } else if (key == "input_height") {
    c.input_height = As<int>(v, key, source, "an integer");
  } else if (key == "channel_order") {
    c.channel_order = As<std::string>(v, key, source, "rgb or bgr");
  } else if (key == "mean" || key == "std") {
    if (!v.IsSequence() || v.size() != 3)
      throw io::InputError(source, "'" + key + "' must be a list of 3 numbers");
    auto& dst = key == "mean" ? c.mean : c.std;
    for (size_t i = 0; i < 3; ++i) dst[i] = As<double>(v[i], key, source, "a number");
  } else if (key == "output") {
    c.output = FromString<OutputKind>(As<std::string>(v, key, source, "logits or labels"));
  } else if (key == "num_classes") {
    c.num_classes = As<int>(v, key, source, "an integer");
  } else if (key == "confidence") {
    c.confidence =
        FromString<ConfidenceKind>(As<std::string>(v, key, source, "softmax or entropy"));
  } else if (key == "classes") {
    c.classes = As<std::string>(v, key, source, "a class map preset or file");
  } else if (key == "input_name") {
    c.input_name = As<std::string>(v, key, source, "a blob name");
  } else if (key == "output_name") {
    c.output_name = As<std::string>(v, key, source, "a blob name");
  } else {
    return false;
  }
  return true;
}

}  // namespace

OnnxModelConfig ParseOnnxModelConfig(const std::string& text, const std::string& source) {
  const YAML::Node root = io::ParseYamlText(text, source);
  if (!root.IsMap()) throw io::InputError(source, "must be a YAML mapping");
  OnnxModelConfig c;
  try {
    for (const auto& kv : root) {
      const auto key = As<std::string>(kv.first, "(a key)", source, "a key name");
      if (!SetField(c, key, kv.second, source))
        throw io::InputError(source, "unknown key '" + key + "'");
    }
    c.Validate();
  } catch (const YAML::Exception& e) {
    throw io::InputError(source, std::string("malformed YAML: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw io::InputError(source, e.what());
  }
  return c;
}

OnnxModelConfig LoadOnnxModelConfig(const std::string& yaml_path) {
  if (auto problem = io::NotARegularFile(yaml_path)) {
    if (*problem == "file not found")
      throw io::InputError(yaml_path, "missing model description (MODEL.yaml next to MODEL.onnx)");
    throw io::InputError(yaml_path, *problem);
  }
  std::ifstream in(yaml_path, std::ios::binary);
  if (!in) throw io::InputError(yaml_path, "cannot open file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseOnnxModelConfig(text.str(), yaml_path);
}

OnnxSegmenter::OnnxSegmenter(const std::string& model_path)
    : model_path_(model_path), impl_(std::make_unique<Impl>()) {
  const std::string yaml = ModelYamlPath(model_path);
  if (!fs::exists(model_path)) throw io::InputError(model_path, "no such ONNX model");
  config_ = LoadOnnxModelConfig(yaml);
  // The class map: a preset, or a file relative to the YAML's folder.
  std::string classes = config_.classes;
  bool preset = false;
  for (const auto& n : semantics::ClassMap::PresetNames()) preset |= n == classes;
  if (!preset && fs::path(classes).is_relative())
    classes = (fs::path(yaml).parent_path() / classes).string();
  class_map_ = io::LoadClassMap(classes);
  if (class_map_.num_classes != config_.num_classes) {
    throw io::InputError(yaml, "num_classes " + std::to_string(config_.num_classes) +
                                   " differs from class map '" + class_map_.name + "' (" +
                                   std::to_string(class_map_.num_classes) + " classes)");
  }
  try {
    impl_->net = cv::dnn::readNetFromONNX(model_path);
  } catch (const cv::Exception& e) {
    throw io::InputError(model_path, std::string("cannot load ONNX model: ") + e.what());
  }
  if (impl_->net.empty()) throw io::InputError(model_path, "cannot load ONNX model (empty net)");
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  // Check the output layout once on a blank frame so a mismatch fails at load, not mid-run.
  RgbdFrame probe;
  probe.color = ColorImage(config_.input_width, config_.input_height, 3, 128);
  Segment(probe);
}

OnnxSegmenter::~OnnxSegmenter() = default;

namespace {

/// Throws BadFrameError naming the frame's colour (or depth) file when it has no RGB image: the
/// problem is the frame's, not the model's.
void CheckColour(const RgbdFrame& frame) {
  if (!frame.color.empty() && frame.color.channels == 3) return;
  const std::string what = !frame.color_name.empty()   ? frame.color_name
                           : !frame.depth_name.empty() ? "frame " + std::to_string(frame.index) +
                                                             " (" + frame.depth_name + ")"
                                                       : "frame " + std::to_string(frame.index);
  throw io::BadFrameError(what,
                          "no RGB colour image to segment (expected an 8-bit colour "
                          "image for --segmenter onnx, found " +
                              std::string(frame.color.empty() ? "none" : "another layout") + ")");
}

/// Pre-processing: resize, channel order, (x - mean) / std, NCHW blob.
cv::Mat InputBlob(const RgbdFrame& frame, const OnnxModelConfig& config) {
  cv::Mat rgb(frame.color.height, frame.color.width, CV_8UC3,
              const_cast<uint8_t*>(frame.color.data.data()));
  cv::Mat resized, f32;
  cv::resize(rgb, resized, cv::Size(config.input_width, config.input_height), 0, 0,
             cv::INTER_LINEAR);
  if (config.channel_order == "bgr") cv::cvtColor(resized, resized, cv::COLOR_RGB2BGR);
  resized.convertTo(f32, CV_32FC3);
  f32 -= cv::Scalar(config.mean[0], config.mean[1], config.mean[2]);
  cv::divide(f32, cv::Scalar(config.std[0], config.std[1], config.std[2]), f32);
  return cv::dnn::blobFromImage(f32);
}

/// Logits [1,C,h,w] -> per-pixel argmax labels and softmax / entropy confidence at W x H.
void DecodeLogits(cv::Mat out, const OnnxModelConfig& config, int W, int H,
                  semantics::LabelMap& lm) {
  const size_t n = static_cast<size_t>(W) * H;
  if (out.type() != CV_32F) out.convertTo(out, CV_32F);
  const int C = out.size[1], h = out.size[2], w = out.size[3];
  auto plane = [&](int c) {
    cv::Mat src(h, w, CV_32F, out.ptr<float>(0, c));
    cv::Mat up;
    cv::resize(src, up, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
    return up;
  };
  // Pass 1: argmax of the bilinearly upsampled logits (streaming: one class plane at a time).
  std::vector<float> best(n, -INFINITY);
  for (int c = 0; c < C; ++c) {
    const cv::Mat up = plane(c);
    const auto* p = up.ptr<float>(0);
    for (size_t i = 0; i < n; ++i) {
      if (p[i] > best[i]) {
        best[i] = p[i];
        lm.labels.data[i] = static_cast<uint16_t>(c);
      }
    }
  }
  // Pass 2: Z = sum exp(x - max), S = sum exp(x - max)(x - max): softmax max = 1 / Z,
  // entropy H = log Z - S / Z.
  std::vector<float> z(n, 0.0f), s(n, 0.0f);
  for (int c = 0; c < C; ++c) {
    const cv::Mat up = plane(c);
    const auto* p = up.ptr<float>(0);
    for (size_t i = 0; i < n; ++i) {
      const float x = p[i] - best[i];
      const float e = std::exp(x);
      z[i] += e;
      s[i] += e * x;
    }
  }
  const float log_c = C > 1 ? std::log(static_cast<float>(C)) : 1.0f;
  for (size_t i = 0; i < n; ++i) {
    if (config.confidence == ConfidenceKind::kSoftmax) {
      lm.confidence.data[i] = 1.0f / z[i];
    } else {
      const float ent = std::log(z[i]) - s[i] / z[i];
      lm.confidence.data[i] = std::clamp(1.0f - ent / log_c, 0.0f, 1.0f);
    }
  }
}

/// Labels [1,h,w] or [1,1,h,w] -> nearest-upsampled labels at W x H; throws for an id outside
/// the model's classes.
void DecodeLabels(const cv::Mat& out, const OnnxModelConfig& config, const std::string& model_path,
                  const std::string& yaml, int W, int H, semantics::LabelMap& lm) {
  const size_t n = static_cast<size_t>(W) * H;
  const int h = out.size[out.dims - 2], w = out.size[out.dims - 1];
  cv::Mat lab(h, w, CV_32F);
  cv::Mat flat = out.reshape(1, h);  // h x w (any depth)
  flat.convertTo(lab, CV_32F);
  cv::Mat up;
  cv::resize(lab, up, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
  const auto* p = up.ptr<float>(0);
  for (size_t i = 0; i < n; ++i) {
    const long id = std::lround(p[i]);
    if (id < 0 || id >= config.num_classes) {
      throw io::InputError(model_path, "label " + std::to_string(id) + " outside 0.." +
                                           std::to_string(config.num_classes - 1) + " of " + yaml);
    }
    lm.labels.data[i] = static_cast<uint16_t>(id);
  }
}

}  // namespace

semantics::LabelMap OnnxSegmenter::Segment(const RgbdFrame& frame) {
  CheckColour(frame);
  const int W = frame.depth.empty() ? frame.color.width : frame.depth.width();
  const int H = frame.depth.empty() ? frame.color.height : frame.depth.height();
  const cv::Mat blob = InputBlob(frame, config_);
  cv::Mat out;
  try {
    if (config_.input_name.empty())
      impl_->net.setInput(blob);
    else
      impl_->net.setInput(blob, config_.input_name);
    out = config_.output_name.empty() ? impl_->net.forward()
                                      : impl_->net.forward(config_.output_name);
  } catch (const cv::Exception& e) {
    throw io::InputError(model_path_, std::string("forward pass failed: ") + e.what());
  }
  const std::string yaml = ModelYamlPath(model_path_);
  semantics::LabelMap lm;
  lm.labels = Image<uint16_t>(W, H, 1, 0);
  lm.confidence = Image<float>(W, H, 1, 1.0f);
  if (config_.output == OutputKind::kLogits) {
    if (out.dims != 4 || out.size[0] != 1 || out.size[1] != config_.num_classes) {
      throw io::InputError(model_path_, "output shape " + ShapeString(out) + " does not match " +
                                            yaml + ": expected logits [1," +
                                            std::to_string(config_.num_classes) + ",h,w]");
    }
    DecodeLogits(out, config_, W, H, lm);
  } else {
    const bool ok = (out.dims == 3 && out.size[0] == 1) ||
                    (out.dims == 4 && out.size[0] == 1 && out.size[1] == 1);
    if (!ok) {
      throw io::InputError(model_path_, "output shape " + ShapeString(out) + " does not match " +
                                            yaml + ": expected labels [1,h,w] or [1,1,h,w]");
    }
    DecodeLabels(out, config_, model_path_, yaml, W, H, lm);
  }
  return lm;
}

}  // namespace strux::onnx
