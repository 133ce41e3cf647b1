#include "backends/labels/labels_segmenter.hpp"

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "io/errors.hpp"
#include "io/image_io.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

/// The 8- or 16-bit single-channel image at `path` (io's PNG/PGM/BMP decoders, with their
/// size limits and errors naming the file).
GrayImage ReadSingleChannel(const std::string& path, const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st))
    throw BadFrameError(path, std::string("no ") + what + " image for this frame");
  // A FIFO or device would block the read (or never end): only regular files are images.
  if (!fs::is_regular_file(st))
    throw BadFrameError(path, std::string(what) + " image is not a regular file");
  return ReadGrayImage(path, std::string(what) + " image");
}

/// `m` at W x H: unchanged when it already is, else resized (nearest, so ids stay ids) when
/// `resize`, else a BadFrameError naming `path`.
GrayImage Sized(GrayImage m, int W, int H, bool resize, const std::string& path, const char* what) {
  if (m.values.width == W && m.values.height == H) return m;
  if (!resize) {
    throw BadFrameError(path, std::string(what) + " image is " + std::to_string(m.values.width) +
                                  "x" + std::to_string(m.values.height) + " but the frame is " +
                                  std::to_string(W) + "x" + std::to_string(H));
  }
  const cv::Mat src(m.values.height, m.values.width, CV_16UC1, m.values.data.data());
  Image<uint16_t> out(W, H, 1);
  cv::Mat dst(H, W, CV_16UC1, out.data.data());
  cv::resize(src, dst, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
  if (dst.ptr<uint16_t>(0) != out.data.data()) {  // resize reallocated: copy the rows back.
    for (int v = 0; v < H; ++v) {
      std::copy(dst.ptr<uint16_t>(v), dst.ptr<uint16_t>(v) + W,
                out.data.begin() + static_cast<size_t>(v) * W);
    }
  }
  m.values = std::move(out);
  return m;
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
  out.labels = Sized(ReadSingleChannel(label_path, "label"), W, H, config_.resize_nearest,
                     label_path, "label")
                   .values;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const uint16_t id = out.labels.at(u, v);
      if (config_.num_classes > 0 && id >= config_.num_classes) {
        throw BadFrameError(label_path, "class id " + std::to_string(id) + " at pixel (" +
                                            std::to_string(u) + ", " + std::to_string(v) +
                                            ") is outside class map '" + config_.class_map_name +
                                            "' (ids 0.." + std::to_string(config_.num_classes - 1) +
                                            ")");
      }
    }
  }
  out.confidence = Image<float>(W, H, 1, 1.0f);
  if (!config_.confidence_dir.empty()) {
    const std::string p = LabelPath(config_.confidence_dir, frame.color_name);
    const GrayImage c =
        Sized(ReadSingleChannel(p, "confidence"), W, H, config_.resize_nearest, p, "confidence");
    if (c.bit_depth != 8) throw BadFrameError(p, "confidence image must be 8-bit (255 = certain)");
    for (size_t i = 0; i < c.values.data.size(); ++i) {
      out.confidence.data[i] = static_cast<float>(c.values.data[i]) / 255.0f;
    }
  }
  if (!config_.instances_dir.empty()) {
    const std::string p = LabelPath(config_.instances_dir, frame.color_name);
    out.instances =
        Sized(ReadSingleChannel(p, "instance"), W, H, config_.resize_nearest, p, "instance").values;
  }
  return out;
}

}  // namespace strux::io
