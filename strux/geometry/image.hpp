#pragma once
/// \file image.hpp
/// Minimal row-major image containers for the core library. The core has no OpenCV dependency;
/// readers in `io/` convert from cv::Mat at the edge.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace strux {

/// A dense row-major image with `channels` interleaved values per pixel.
template <typename T>
struct Image {
  int width = 0;        ///< Columns, in pixels.
  int height = 0;       ///< Rows, in pixels.
  int channels = 1;     ///< Interleaved values per pixel.
  std::vector<T> data;  ///< width * height * channels values, row-major.

  Image() = default;
  /// Allocates a width x height image filled with `fill`. Precondition: width, height >= 0.
  Image(int w, int h, int c = 1, T fill = T{})
      : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, fill) {
    if (w < 0 || h < 0 || c <= 0) throw std::invalid_argument("Image: negative size");
  }
  bool empty() const { return data.empty(); }
  size_t pixels() const { return static_cast<size_t>(width) * height; }
  T& at(int u, int v, int c = 0) {
    return data[(static_cast<size_t>(v) * width + u) * channels + c];
  }
  const T& at(int u, int v, int c = 0) const {
    return data[(static_cast<size_t>(v) * width + u) * channels + c];
  }
};

/// 8-bit RGB colour image (channels == 3, R first).
using ColorImage = Image<uint8_t>;

/// Raw depth as delivered by the sensor or dataset, with its scale.
/// A raw value of 0 or 65535 means "no measurement" (7-Scenes uses 65535 as well as 0).
struct DepthImage {
  Image<uint16_t> raw;          ///< Raw depth values.
  double depth_scale = 1000.0;  ///< Raw units per metre (1000 for mm, 5000 for TUM/ICL).

  int width() const { return raw.width; }
  int height() const { return raw.height; }
  bool empty() const { return raw.empty(); }
  /// True when raw value `r` is a measurement.
  static bool IsValid(uint16_t r) { return r != 0 && r != 65535; }
  /// Depth of pixel index `i` (row-major) in metres; 0 when invalid.
  float MetresAt(size_t i) const {
    const uint16_t r = raw.data[i];
    return IsValid(r) ? static_cast<float>(r / depth_scale) : 0.0f;
  }
};

}  // namespace strux
