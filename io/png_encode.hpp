#pragma once
/// \file png_encode.hpp
/// PNG encoding with libpng. strux writes its PNGs (masks, depth, overlays, plots) this way and
/// not through cv::imwrite / cv::imencode: OpenCV builds its codec table on the first codec call,
/// and Debian's OpenCV then registers its GDAL decoder, whose GDALAllRegister() takes GDAL's
/// mutexes in both orders (a ThreadSanitizer lock-order report on every run; docs/fuzzing.md).

#include <cstddef>
#include <string>

namespace cv {
class Mat;
}

namespace strux::io {

/// Pixel layout of the rows handed to EncodePng.
struct PngLayout {
  int width = 0;                ///< Pixels per row, >= 1.
  int height = 0;               ///< Rows, >= 1.
  int channels = 1;             ///< 1 (grey) or 3 (RGB, or BGR when `bgr`).
  int bit_depth = 8;            ///< 8 or 16 (16-bit samples in host byte order).
  size_t row_stride_bytes = 0;  ///< Bytes from one row to the next; 0 = tightly packed.
  bool bgr = false;             ///< 3-channel rows are in OpenCV's B, G, R order.
  int compression_level = 3;    ///< zlib level 0..9 (3: fast, close to the best size).
};

/// The PNG file bytes of `pixels` laid out as `layout`. Throws std::invalid_argument for a bad
/// layout and std::runtime_error when libpng fails.
std::string EncodePng(const void* pixels, const PngLayout& layout);

/// EncodePng, then writes the bytes to `path` (replaced atomically). Throws InputError naming
/// `path` when encoding or writing fails.
void WritePng(const std::string& path, const void* pixels, const PngLayout& layout);

/// EncodePng of an OpenCV image: CV_8UC1, CV_8UC3 (B, G, R, OpenCV's order) or CV_16UC1, any
/// row stride. Throws std::invalid_argument for another type.
std::string EncodePng(const cv::Mat& image, int compression_level = 3);

/// EncodePng(image), then writes `path` atomically. Throws InputError naming `path`.
void WritePng(const std::string& path, const cv::Mat& image, int compression_level = 3);

}  // namespace strux::io
