/// \file png_encode.cpp
/// EncodePng on libpng's write API with an in-memory sink (io/png_encode.hpp says why not
/// OpenCV's encoder).
#include "io/png_encode.hpp"

#include <png.h>

#include <csetjmp>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

#include "io/errors.hpp"
#include "io/scene_graph_io.hpp"

namespace strux::io {
namespace {

struct PngSink {
  std::string bytes;
  std::string error;
};

void OnPngError(png_structp png, png_const_charp msg) {
  static_cast<PngSink*>(png_get_error_ptr(png))->error = msg ? msg : "libpng error";
  png_longjmp(png, 1);
}
void OnPngWarning(png_structp, png_const_charp) {}
void OnPngWrite(png_structp png, png_bytep data, png_size_t n) {
  static_cast<PngSink*>(png_get_io_ptr(png))->bytes.append(reinterpret_cast<const char*>(data), n);
}
void OnPngFlush(png_structp) {}

void CheckLayout(const PngLayout& l) {
  if (l.width < 1 || l.height < 1) throw std::invalid_argument("EncodePng: empty image");
  if (l.channels != 1 && l.channels != 3)
    throw std::invalid_argument("EncodePng: channels must be 1 or 3");
  if (l.bit_depth != 8 && l.bit_depth != 16)
    throw std::invalid_argument("EncodePng: bit_depth must be 8 or 16");
  if (l.compression_level < 0 || l.compression_level > 9)
    throw std::invalid_argument("EncodePng: compression_level must be in 0..9");
}

/// Runs libpng over the rows; returns false (with sink.error set) when libpng failed. Kept free
/// of C++ objects with destructors between setjmp and the writes, as longjmp requires.
bool WriteRows(png_structp png, png_infop info, const std::vector<png_bytep>& rows,
               const PngLayout& l) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, static_cast<png_uint_32>(l.width), static_cast<png_uint_32>(l.height),
               l.bit_depth, l.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, l.compression_level);
  png_write_info(png, info);
  // PNG stores 16-bit samples big-endian; strux's images are in host (little-endian) order.
  if (l.bit_depth == 16) png_set_swap(png);
  if (l.bgr) png_set_bgr(png);
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

std::string EncodePng(const void* pixels, const PngLayout& layout) {
  CheckLayout(layout);
  const size_t packed =
      static_cast<size_t>(layout.width) * layout.channels * (layout.bit_depth / 8);
  const size_t stride = layout.row_stride_bytes ? layout.row_stride_bytes : packed;
  if (stride < packed) throw std::invalid_argument("EncodePng: row stride shorter than a row");
  std::vector<png_bytep> rows(static_cast<size_t>(layout.height));
  auto* base = static_cast<png_bytep>(const_cast<void*>(pixels));
  for (size_t v = 0; v < rows.size(); ++v) rows[v] = base + v * stride;
  PngSink sink;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, OnPngError, OnPngWarning);
  if (!png) throw std::runtime_error("EncodePng: libpng could not start");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw std::runtime_error("EncodePng: libpng could not start");
  }
  png_set_write_fn(png, &sink, OnPngWrite, OnPngFlush);
  const bool ok = WriteRows(png, info, rows, layout);
  png_destroy_write_struct(&png, &info);
  if (!ok) throw std::runtime_error("EncodePng: " + sink.error);
  return std::move(sink.bytes);
}

std::string EncodePng(const cv::Mat& image, int compression_level) {
  PngLayout l;
  l.width = image.cols;
  l.height = image.rows;
  l.channels = image.channels();
  l.bit_depth = image.depth() == CV_16U ? 16 : 8;
  l.row_stride_bytes = image.step[0];
  l.bgr = image.channels() == 3;
  l.compression_level = compression_level;
  const int t = image.type();
  if (t != CV_8UC1 && t != CV_8UC3 && t != CV_16UC1)
    throw std::invalid_argument("EncodePng: image must be 8-bit grey, 8-bit BGR or 16-bit grey");
  return EncodePng(image.data, l);
}

void WritePng(const std::string& path, const cv::Mat& image, int compression_level) {
  std::string bytes;
  try {
    bytes = EncodePng(image, compression_level);
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot encode PNG: ") + e.what());
  }
  WriteFileAtomically(path, bytes);
}

void WritePng(const std::string& path, const void* pixels, const PngLayout& layout) {
  std::string bytes;
  try {
    bytes = EncodePng(pixels, layout);
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot encode PNG: ") + e.what());
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace strux::io
