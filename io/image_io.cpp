#include "io/image_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

namespace strux::io {
namespace {

namespace fs = std::filesystem;

std::string DescribeType(const cv::Mat& m) {
  const char* depth = "unknown-depth";
  switch (m.depth()) {
    case CV_8U:
      depth = "8-bit";
      break;
    case CV_8S:
      depth = "8-bit signed";
      break;
    case CV_16U:
      depth = "16-bit";
      break;
    case CV_16S:
      depth = "16-bit signed";
      break;
    case CV_32S:
      depth = "32-bit integer";
      break;
    case CV_32F:
      depth = "32-bit float";
      break;
    case CV_64F:
      depth = "64-bit float";
      break;
    default:
      break;
  }
  return std::string(depth) + " " + std::to_string(m.channels()) + "-channel";
}

/// Reads the whole file into memory (so that a missing or unreadable file gets its own message
/// and OpenCV only ever sees bytes).
std::vector<uchar> ReadBytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw BadFrameError(path, "file not found");
  if (fs::is_directory(path, ec)) throw BadFrameError(path, "is a folder, expected an image");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw BadFrameError(path, "cannot open file for reading");
  std::vector<uchar> bytes;
  const auto size = fs::file_size(path, ec);
  if (!ec) bytes.resize(static_cast<size_t>(size));
  const size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  if (got != bytes.size()) throw BadFrameError(path, "read error");
  if (bytes.empty()) throw BadFrameError(path, "file is empty");
  return bytes;
}

/// Decodes `bytes` with `flags` into `*dst` (reusing its buffer when size and type match).
void DecodeInto(const std::string& path, const std::vector<uchar>& bytes, int flags, cv::Mat* dst) {
  try {
    cv::imdecode(bytes, flags, dst);
  } catch (const cv::Exception& e) {
    throw BadFrameError(path, std::string("cannot decode image: ") + e.what());
  }
  if (dst->empty()) {
    throw BadFrameError(path, "cannot decode image (corrupt or unsupported format)");
  }
}

cv::Mat DecodeFile(const std::string& path, int flags) {
  cv::Mat m;
  DecodeInto(path, ReadBytes(path), flags, &m);
  return m;
}

/// PNG IHDR size from the first bytes of a file in memory.
std::optional<std::pair<int, int>> PngSizeOf(const unsigned char* h, size_t n) {
  static constexpr std::array<unsigned char, 8> kSig{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n < 24 || !std::equal(kSig.begin(), kSig.end(), h)) return std::nullopt;
  if (h[12] != 'I' || h[13] != 'H' || h[14] != 'D' || h[15] != 'R') return std::nullopt;
  auto be32 = [&](int o) {
    return static_cast<int>((uint32_t{h[o]} << 24) | (uint32_t{h[o + 1]} << 16) |
                            (uint32_t{h[o + 2]} << 8) | uint32_t{h[o + 3]});
  };
  const int w = be32(16), hgt = be32(20);
  if (w <= 0 || hgt <= 0 || w > (1 << 16) || hgt > (1 << 16)) return std::nullopt;
  return std::make_pair(w, hgt);
}

}  // namespace

DepthImage ReadDepthImage(const std::string& path, double depth_scale) {
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    throw BadFrameError(path, "depth scale must be positive, got " + std::to_string(depth_scale));
  }
  const std::vector<uchar> bytes = ReadBytes(path);
  DepthImage depth;
  depth.depth_scale = depth_scale;
  // For a PNG, decode straight into the result's buffer (no second allocation and copy).
  cv::Mat m;
  if (const auto wh = PngSizeOf(bytes.data(), bytes.size())) {
    depth.raw = Image<uint16_t>(wh->first, wh->second, 1);
    m = cv::Mat(wh->second, wh->first, CV_16UC1, depth.raw.data.data());
  }
  const uint16_t* const own = depth.raw.data.data();
  DecodeInto(path, bytes, cv::IMREAD_UNCHANGED, &m);
  if (m.type() != CV_16UC1) {
    throw BadFrameError(path, "depth image must be 16-bit single-channel, got " + DescribeType(m) +
                                  " (" + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                  ")");
  }
  if (m.ptr<uint16_t>(0) != own || depth.raw.data.empty()) {
    depth.raw = Image<uint16_t>(m.cols, m.rows, 1);
    for (int v = 0; v < m.rows; ++v) {
      const uint16_t* row = m.ptr<uint16_t>(v);
      std::copy(row, row + m.cols, depth.raw.data.begin() + static_cast<size_t>(v) * m.cols);
    }
  }
  return depth;
}

ColorImage ReadColorImage(const std::string& path, int width, int height) {
  cv::Mat m = DecodeFile(path, cv::IMREAD_UNCHANGED);
  if (m.depth() == CV_16U) {
    m.convertTo(m, CV_8U, 1.0 / 257.0);
  } else if (m.depth() != CV_8U) {
    throw BadFrameError(path, "colour image must be 8- or 16-bit, got " + DescribeType(m));
  }
  int code = 0;
  switch (m.channels()) {
    case 1:
      code = cv::COLOR_GRAY2RGB;
      break;
    case 3:
      code = cv::COLOR_BGR2RGB;
      break;
    case 4:
      code = cv::COLOR_BGRA2RGB;
      break;
    default:
      throw BadFrameError(path,
                          "colour image must have 1, 3 or 4 channels, got " + DescribeType(m));
  }
  if (width > 0 && height > 0 && (m.cols != width || m.rows != height)) {
    cv::Mat resized;
    const bool shrink = width < m.cols && height < m.rows;
    cv::resize(m, resized, cv::Size(width, height), 0, 0,
               shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    m = resized;
  }
  // Convert straight into the result's buffer (cvtColor reuses a destination of the right size).
  ColorImage out(m.cols, m.rows, 3);
  cv::Mat dst(m.rows, m.cols, CV_8UC3, out.data.data());
  cv::cvtColor(m, dst, code);
  if (dst.ptr<uint8_t>(0) != out.data.data()) {
    for (int v = 0; v < dst.rows; ++v) {
      const uint8_t* row = dst.ptr<uint8_t>(v);
      std::copy(row, row + 3 * dst.cols, out.data.begin() + static_cast<size_t>(v) * 3 * dst.cols);
    }
  }
  return out;
}

std::optional<std::pair<int, int>> ReadPngSize(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::array<unsigned char, 24> h{};
  if (!in.read(reinterpret_cast<char*>(h.data()), h.size())) return std::nullopt;
  return PngSizeOf(h.data(), h.size());
}

std::optional<double> MedianDepthM(const DepthImage& depth) {
  // A strided sample (about 20k pixels for VGA) is plenty for a median and keeps this cheap.
  const size_t n = depth.raw.data.size();
  const size_t step = std::max<size_t>(1, n / 20000);
  std::vector<uint16_t> valid;
  valid.reserve(n / step + 1);
  for (size_t i = 0; i < n; i += step) {
    if (DepthImage::IsValid(depth.raw.data[i])) valid.push_back(depth.raw.data[i]);
  }
  if (valid.empty()) {
    // The sample may miss sparse valid pixels; fall back to a full scan.
    for (size_t i = 0; i < n; ++i) {
      if (DepthImage::IsValid(depth.raw.data[i])) valid.push_back(depth.raw.data[i]);
    }
  }
  if (valid.empty()) return std::nullopt;
  auto mid = valid.begin() + valid.size() / 2;
  std::nth_element(valid.begin(), mid, valid.end());
  return *mid / depth.depth_scale;
}

void CheckDepthPlausible(const DepthImage& depth, const std::string& path) {
  const auto median = MedianDepthM(depth);
  if (!median) throw BadFrameError(path, "depth image has no valid pixels (all 0 or 65535)");
  if (*median > 20.0 || *median < 0.1) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "depth scale looks wrong: median %.3g m with scale %g; pass --depth-scale",
                  *median, depth.depth_scale);
    throw BadFrameError(path, buf);
  }
}

void WriteDepthPng(const std::string& path, const DepthImage& depth) {
  cv::Mat m(depth.height(), depth.width(), CV_16UC1, const_cast<uint16_t*>(depth.raw.data.data()));
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot write depth image: ") + e.what());
  }
  if (!ok) throw InputError(path, "cannot write depth image");
}

void WriteColorImage(const std::string& path, const ColorImage& color) {
  if (color.channels != 3) throw InputError(path, "colour image must have 3 channels");
  cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<uint8_t*>(color.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot write colour image: ") + e.what());
  }
  if (!ok) throw InputError(path, "cannot write colour image");
}

}  // namespace strux::io
