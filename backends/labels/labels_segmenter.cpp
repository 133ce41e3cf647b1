#include "backends/labels/labels_segmenter.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/errors.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

cv::Mat ReadSingleChannel(const std::string& path, const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st))
    throw BadFrameError(path, std::string("no ") + what + " image for this frame");
  // A FIFO or device would block imread (or never end): only regular files are images.
  if (!fs::is_regular_file(st))
    throw BadFrameError(path, std::string(what) + " image is not a regular file");
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw BadFrameError(path, std::string("cannot decode ") + what + " image");
  if (m.channels() != 1) {
    throw BadFrameError(path, std::string(what) + " image must be single-channel, it has " +
                                  std::to_string(m.channels()) + " channels");
  }
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    throw BadFrameError(path, std::string(what) + " image must be 8- or 16-bit");
  return m;
}

cv::Mat Sized(cv::Mat m, int W, int H, bool resize, const std::string& path, const char* what) {
  if (m.cols == W && m.rows == H) return m;
  if (!resize) {
    throw BadFrameError(path, std::string(what) + " image is " + std::to_string(m.cols) + "x" +
                                  std::to_string(m.rows) + " but the frame is " +
                                  std::to_string(W) + "x" + std::to_string(H));
  }
  cv::Mat out;
  cv::resize(m, out, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
  return out;
}

}  // namespace

LabelsSegmenter::LabelsSegmenter(LabelsSegmenterConfig config) : config_(std::move(config)) {
  if (config_.labels_dir.empty()) throw InputError("--labels", "a label folder is required");
  for (const std::string* dir :
       {&config_.labels_dir, &config_.confidence_dir, &config_.instances_dir}) {
    if (!dir->empty() && !fs::is_directory(*dir)) throw InputError(*dir, "no such folder");
  }
}

std::string LabelsSegmenter::LabelPath(const std::string& dir,
                                       const std::string& color_name) const {
  const fs::path name = fs::path(color_name).filename();
  const fs::path exact = fs::path(dir) / name;
  if (fs::exists(exact) && exact.extension() == ".png") return exact.string();
  return (fs::path(dir) / name.stem()).string() + ".png";
}

semantics::LabelMap LabelsSegmenter::Segment(const RgbdFrame& frame) {
  if (frame.color_name.empty()) {
    throw InputError(config_.labels_dir, "frame " + std::to_string(frame.index) +
                                             " has no colour file name to match a label image");
  }
  const int W = frame.depth.empty() ? frame.color.width : frame.depth.width();
  const int H = frame.depth.empty() ? frame.color.height : frame.depth.height();
  semantics::LabelMap out;
  const std::string label_path = LabelPath(config_.labels_dir, frame.color_name);
  cv::Mat lab = Sized(ReadSingleChannel(label_path, "label"), W, H, config_.resize_nearest,
                      label_path, "label");
  lab.convertTo(lab, CV_16U);
  out.labels = Image<uint16_t>(W, H, 1, 0);
  for (int v = 0; v < H; ++v) {
    const auto* row = lab.ptr<uint16_t>(v);
    for (int u = 0; u < W; ++u) {
      if (config_.num_classes > 0 && row[u] >= config_.num_classes) {
        throw BadFrameError(label_path, "class id " + std::to_string(row[u]) + " at pixel (" +
                                            std::to_string(u) + ", " + std::to_string(v) +
                                            ") is outside class map '" + config_.class_map_name +
                                            "' (ids 0.." + std::to_string(config_.num_classes - 1) +
                                            ")");
      }
      out.labels.at(u, v) = row[u];
    }
  }
  out.confidence = Image<float>(W, H, 1, 1.0f);
  if (!config_.confidence_dir.empty()) {
    const std::string p = LabelPath(config_.confidence_dir, frame.color_name);
    cv::Mat c =
        Sized(ReadSingleChannel(p, "confidence"), W, H, config_.resize_nearest, p, "confidence");
    if (c.depth() != CV_8U)
      throw BadFrameError(p, "confidence image must be 8-bit (255 = certain)");
    for (int v = 0; v < H; ++v) {
      const auto* row = c.ptr<uint8_t>(v);
      for (int u = 0; u < W; ++u) out.confidence.at(u, v) = static_cast<float>(row[u]) / 255.0f;
    }
  }
  if (!config_.instances_dir.empty()) {
    const std::string p = LabelPath(config_.instances_dir, frame.color_name);
    cv::Mat inst =
        Sized(ReadSingleChannel(p, "instance"), W, H, config_.resize_nearest, p, "instance");
    inst.convertTo(inst, CV_16U);
    out.instances = Image<uint16_t>(W, H, 1, 0);
    for (int v = 0; v < H; ++v) {
      const auto* row = inst.ptr<uint16_t>(v);
      for (int u = 0; u < W; ++u) out.instances.at(u, v) = row[u];
    }
  }
  return out;
}

}  // namespace strux::io
