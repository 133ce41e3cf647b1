/// \file single_frame.cpp
/// The single-frame dataset and its depth decoders. The format guess relies on what each
/// encoding leaves in the raw values: SUN's rotation puts the top three bits of millimetres in
/// the low three, which are thus 0 below 8.192 m and 1 up to 16.383 m; TUM's Kinect data is
/// millimetres times 5; NYU is a PGM of 11-bit disparity (either byte order: ConvertNyu).
#include "io/single_frame.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "io/errors.hpp"
#include "io/image_io.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

constexpr std::array<std::pair<DepthFormat, const char*>, 6> kFormatNames{
    {{DepthFormat::kAuto, "auto"},
     {DepthFormat::kMillimetres, "mm"},
     {DepthFormat::kTum, "tum"},
     {DepthFormat::kNyuPgm, "nyu-pgm"},
     {DepthFormat::kSun, "sun"},
     {DepthFormat::kRaw, "raw"}}};

// Medians of whole indoor views from an RGB-D sensor lie in this range, metres.
constexpr double kMinMedianM = 0.3, kMaxMedianM = 8.0;
// Below this median a reading is taken as implausible for a whole view when another reading is
// plausible (TUM's 5000 units per metre read as millimetres is 5x too far, and vice versa).
constexpr double kCloseMedianM = 0.8;

// NYU Depth v2 (Kinect v1) disparity to depth: depth_m = kNyuA / (kNyuB - raw).
constexpr double kNyuA = 351.3, kNyuB = 1092.5;
constexpr uint16_t kNyuMaxRaw = 2047;  // 11-bit disparity; 2047 = no return

bool Plausible(double median_m) { return median_m >= kMinMedianM && median_m <= kMaxMedianM; }

uint16_t Unrotate(uint16_t v) {
  return static_cast<uint16_t>((v >> 3) | static_cast<uint16_t>(v << 13));
}

bool HasPgmExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".pgm";
}

/// Median of the values of `v` (non-empty), reordering it.
double MedianOf(std::vector<uint16_t> v) {
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string Metres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f m", m);
  return buf;
}

DepthImage ConvertNyu(DepthImage d) {
  // PGM is big-endian, as OpenCV reads it, but NYU's raw dumps hold the Kinect's little-endian
  // words: the disparity is 11-bit (<= 2047), so most values above that mean swapped bytes.
  const auto wide = std::count_if(d.raw.data.begin(), d.raw.data.end(),
                                  [](uint16_t r) { return r > kNyuMaxRaw; });
  if (2 * static_cast<size_t>(wide) > d.raw.data.size()) {
    for (uint16_t& r : d.raw.data) r = static_cast<uint16_t>((r >> 8) | (r << 8));
  }
  for (uint16_t& r : d.raw.data) {
    const double m = r < kNyuB ? kNyuA / (kNyuB - r) : 0.0;
    // Disparities at or beyond kNyuB (2047 = no return) and far outliers are invalid.
    r = m > 0.0 && m < 20.0 ? static_cast<uint16_t>(std::lround(m * 1000.0)) : 0;
  }
  d.depth_scale = 1000.0;
  return d;
}

DepthImage ConvertSun(DepthImage d) {
  for (uint16_t& r : d.raw.data) r = Unrotate(r);
  d.depth_scale = 1000.0;
  return d;
}

/// The 3x3 matrix node `name` of `fs` as fx, fy, cx, cy, when present.
std::optional<Eigen::Vector4d> MatrixIntrinsics(const cv::FileStorage& fs, const char* name) {
  const cv::FileNode node = fs[name];
  if (node.empty()) return std::nullopt;
  // RTAB-Map writes rows/cols/data without OpenCV's matrix type tag: read `data` directly.
  const cv::FileNode data = node.isMap() ? node["data"] : node;
  if (!data.isSeq() || data.size() != 9) return std::nullopt;
  std::vector<double> k;
  for (const auto& e : data) k.push_back(e.real());
  return Eigen::Vector4d(k[0], k[4], k[2], k[5]);
}

/// fx fy cx cy from the first line of `path` that is not empty or a '#' comment, when it holds
/// 4 or 6 numbers and nothing else (intrinsics.txt of strux synth and the TUM reader).
std::optional<Eigen::Vector4d> PlainIntrinsics(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::vector<double> v;
    double x = 0.0;
    while (ss >> x) v.push_back(x);
    if (!ss.eof() || (v.size() != 4 && v.size() != 6)) return std::nullopt;
    return Eigen::Vector4d(v[0], v[1], v[2], v[3]);
  }
  return std::nullopt;
}

class SingleFrameDataset : public Dataset {
 public:
  SingleFrameDataset(RgbdFrame frame, std::string description)
      : frame_(std::move(frame)), description_(std::move(description)) {}
  size_t size() const override { return 1; }
  RgbdFrame Read(size_t index) const override {
    if (index != 0)
      throw BadFrameError(description_, "frame " + std::to_string(index) + " of a single frame");
    return frame_;
  }
  PinholeCamera Camera() const override { return frame_.camera; }
  std::string Describe() const override { return description_; }

 private:
  RgbdFrame frame_;
  std::string description_;
};

}  // namespace

const char* DepthFormatName(DepthFormat f) {
  for (const auto& [value, name] : kFormatNames)
    if (value == f) return name;
  return "?";
}

DepthFormat ParseDepthFormat(const std::string& text) {
  std::string names;
  for (const auto& [value, name] : kFormatNames) {
    if (text == name) return value;
    names += (names.empty() ? "" : ", ") + std::string(name);
  }
  throw std::invalid_argument("--depth-format '" + text + "': expected one of " + names);
}

DepthFormat GuessDepthFormat(const std::string& path, const Image<uint16_t>& raw) {
  if (HasPgmExtension(path)) return DepthFormat::kNyuPgm;
  std::vector<uint16_t> valid;
  size_t sun_like = 0, multiples_of_5 = 0;
  for (const uint16_t r : raw.data) {
    if (!DepthImage::IsValid(r)) continue;
    valid.push_back(r);
    sun_like += (r & 7) <= 1;
    multiples_of_5 += r % 5 == 0;
  }
  if (valid.empty()) throw InputError(path, "depth image has no valid pixels (all 0 or 65535)");
  const double n = static_cast<double>(valid.size());
  if (sun_like >= 0.99 * n) {
    std::vector<uint16_t> unrotated(valid);
    for (uint16_t& r : unrotated) r = Unrotate(r);
    if (Plausible(MedianOf(unrotated) / 1000.0)) return DepthFormat::kSun;
  }
  const double median = MedianOf(std::move(valid));
  const double mm_m = median / 1000.0, tum_m = median / 5000.0;
  const bool mm_ok = Plausible(mm_m), tum_ok = Plausible(tum_m);
  // Kinect millimetres times 5 leave only multiples of 5.
  if (tum_ok && multiples_of_5 >= 0.98 * n) return DepthFormat::kTum;
  if (mm_ok && !tum_ok) return DepthFormat::kMillimetres;
  if (tum_ok && !mm_ok) return DepthFormat::kTum;
  if (mm_ok && tum_m < kCloseMedianM) return DepthFormat::kMillimetres;
  throw InputError(path, "cannot tell the depth format: median raw value " +
                             std::to_string(static_cast<long>(median)) + " reads as " +
                             Metres(mm_m) + " in millimetres and " + Metres(tum_m) +
                             " at TUM's 5000 per metre; pass --depth-format mm, tum, nyu-pgm, "
                             "sun, or raw with --depth-scale");
}

DepthImage ReadDepthAs(const std::string& path, DepthFormat format,
                       std::optional<double> depth_scale, DepthFormat* chosen) {
  if (depth_scale && format != DepthFormat::kRaw && format != DepthFormat::kAuto) {
    throw InputError(path, std::string("--depth-scale applies to --depth-format raw, not ") +
                               DepthFormatName(format) + " (whose scale is fixed)");
  }
  if (depth_scale) format = DepthFormat::kRaw;  // a scale given alone means raw units
  if (format == DepthFormat::kRaw && !depth_scale) {
    throw InputError(path, "--depth-format raw needs --depth-scale (raw units per metre)");
  }
  DepthImage d = ReadDepthImage(path, format == DepthFormat::kRaw ? *depth_scale : 1000.0);
  if (format == DepthFormat::kAuto) format = GuessDepthFormat(path, d.raw);
  if (chosen != nullptr) *chosen = format;
  switch (format) {
    case DepthFormat::kTum:
      d.depth_scale = 5000.0;
      return d;
    case DepthFormat::kNyuPgm:
      return ConvertNyu(std::move(d));
    case DepthFormat::kSun:
      return ConvertSun(std::move(d));
    default:
      return d;  // millimetres (scale 1000) or raw (the given scale)
  }
}

Eigen::Vector4d ReadIntrinsicsFile(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path, "calibration file not found");
  if (const auto k = PlainIntrinsics(path)) return *k;
  cv::FileStorage storage;
  try {
    storage.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot parse calibration (OpenCV YAML/XML, or a line "
                                       "fx fy cx cy [width height]): ") +
                               e.what());
  }
  if (!storage.isOpened()) throw InputError(path, "cannot parse calibration (OpenCV YAML/XML)");
  for (const char* name : {"camera_matrix", "IR_intrinsic_params", "depth_intrinsic_params", "K",
                           "RGB_intrinsic_params"}) {
    if (const auto k = MatrixIntrinsics(storage, name)) return *k;
  }
  throw InputError(path,
                   "no 3x3 camera matrix (camera_matrix, IR_intrinsic_params, K, "
                   "RGB_intrinsic_params) in the calibration");
}

std::unique_ptr<Dataset> OpenSingleFrame(const SingleFrameOptions& o) {
  if (o.depth_path.empty()) throw InputError("--depth", "a depth image is required");
  RgbdFrame f;
  DepthFormat used = DepthFormat::kAuto;
  f.depth = ReadDepthAs(o.depth_path, o.depth_format, o.depth_scale, &used);
  if (o.check_depth) CheckDepthPlausible(f.depth, o.depth_path);
  f.depth_name = fs::path(o.depth_path).filename().string();
  f.camera.fx = o.intrinsics[0];
  f.camera.fy = o.intrinsics[1];
  f.camera.cx = o.intrinsics[2];
  f.camera.cy = o.intrinsics[3];
  f.camera.width = f.depth.width();
  f.camera.height = f.depth.height();
  try {
    f.camera.Validate();
  } catch (const std::invalid_argument& e) {
    throw InputError("--intrinsics", e.what());
  }
  if (!o.color_path.empty()) {
    f.color_name = fs::path(o.color_path).filename().string();
    if (o.load_color) f.color = ReadColorImage(o.color_path, f.depth.width(), f.depth.height());
  }
  const std::string description = "frame:" + o.depth_path + " (depth " + DepthFormatName(used) +
                                  (o.color_path.empty() ? "" : ", colour " + o.color_path) + ")";
  return std::make_unique<SingleFrameDataset>(std::move(f), description);
}

}  // namespace strux::io
