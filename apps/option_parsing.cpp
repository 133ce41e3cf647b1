/// \file option_parsing.cpp
/// The --frames, --intrinsics and --gravity parsers.
#include "apps/option_parsing.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace strux::apps {

namespace {

/// The whole of `text` as a decimal integer, or std::nullopt (also on overflow).
std::optional<long long> ParseInteger(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (errno == ERANGE || end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

/// The whole of `text` as a finite number, or std::nullopt.
std::optional<double> ParseFinite(const std::string& text) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string FormatNumber(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

}  // namespace

std::vector<double> ParseNumberList(const std::string& option, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size() || !std::isfinite(x))
      throw std::runtime_error(option + " '" + text + "': '" + tok + "' is not a number");
    v.push_back(x);
  }
  return v;
}

Eigen::Vector3d ParseGravity(const std::string& text) {
  const std::vector<double> v = ParseNumberList("--gravity", text);
  if (v.size() != 3) throw std::runtime_error("--gravity '" + text + "': expected x,y,z");
  const Eigen::Vector3d g(v[0], v[1], v[2]);
  if (g.norm() < 1e-9) throw std::runtime_error("--gravity '" + text + "': zero vector");
  return g.normalized();
}

Eigen::Vector4d ParseIntrinsics(const std::string& text) {
  const std::vector<double> v = ParseNumberList("--intrinsics", text);
  if (v.size() != 4) {
    throw std::runtime_error("--intrinsics '" + text + "': expected fx,fy,cx,cy (4 numbers)");
  }
  // Whether the principal point lies inside the image is checked when the dataset (and so the
  // image size) is known.
  for (int i = 0; i < 2; ++i) {
    if (!(v[i] >= 1.0)) {
      throw std::runtime_error("--intrinsics '" + text + "': " + (i == 0 ? "fx" : "fy") +
                               " must be a focal length of at least 1 pixel, got " +
                               FormatNumber(v[i]));
    }
  }
  for (int i = 2; i < 4; ++i) {
    if (v[i] < 0.0) {
      throw std::runtime_error("--intrinsics '" + text + "': " + (i == 2 ? "cx" : "cy") +
                               " must be >= 0 (a pixel coordinate), got " + FormatNumber(v[i]));
    }
  }
  return {v[0], v[1], v[2], v[3]};
}

CLI::Validator IntegerInRange(long long lo, long long hi) {
  const std::string expected =
      "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const auto v = ParseInteger(text);
        if (v && *v >= lo && *v <= hi) return "";
        return expected + " (got '" + text + "')";
      },
      "INT in " + std::to_string(lo) + ".." + std::to_string(hi), "IntegerInRange");
}

CLI::Validator FiniteAbove(double lo) {
  const std::string expected = "must be a finite number > " + FormatNumber(lo);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const auto v = ParseFinite(text);
        if (v && *v > lo) return "";
        return expected + " (got '" + text + "')";
      },
      "NUMBER > " + FormatNumber(lo), "FiniteAbove");
}

std::pair<size_t, size_t> ParseFrameRange(const std::string& text, size_t size) {
  if (text.empty()) return {0, size};
  const auto colon = text.find(':');
  auto parse = [&](const std::string& s, size_t fallback) -> size_t {
    if (s.empty()) return fallback;
    if (!std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
      throw std::runtime_error("--frames '" + text + "': expected A:B with non-negative integers");
    }
    errno = 0;
    const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
    if (errno == ERANGE || v > std::numeric_limits<size_t>::max()) {
      throw std::runtime_error("--frames '" + text + "': '" + s +
                               "' is too large (expected a frame index of at most " +
                               std::to_string(std::numeric_limits<size_t>::max()) + ")");
    }
    return static_cast<size_t>(v);
  };
  if (colon == std::string::npos) {
    throw std::runtime_error("--frames '" + text + "': expected A:B (half-open, B optional)");
  }
  const size_t a = parse(text.substr(0, colon), 0);
  const size_t b = std::min(parse(text.substr(colon + 1), size), size);
  if (a >= b) {
    throw std::runtime_error("--frames '" + text + "' selects no frame of the " +
                             std::to_string(size) + "-frame sequence");
  }
  return {a, b};
}

void AddDatasetOptions(CLI::App* sub, DatasetCliOptions& o) {
  sub->add_option("--dataset", o.dataset,
                  "Dataset spec KIND:DIR, KIND one of tum, icl, scannet, 7scenes")
      ->required();
  sub->add_option("--frames", o.frames, "Half-open frame range A:B (B optional), e.g. 100:200");
  // A stride above a million frames (hours of video at 30 Hz) cannot be meant.
  sub->add_option("--stride", o.stride, "Process every K-th frame of the range")
      ->check(IntegerInRange(1, kMaxStride));
  sub->add_option("--intrinsics", o.intrinsics, "Override intrinsics: fx,fy,cx,cy (pixels)");
  sub->add_option("--depth-scale", o.depth_scale, "Override raw depth units per metre")
      ->check(FiniteAbove(0.0));
}

io::DatasetOptions ReaderOptions(const DatasetCliOptions& o, bool load_color) {
  io::DatasetOptions dopt;
  if (!o.intrinsics.empty()) dopt.intrinsics = ParseIntrinsics(o.intrinsics);
  if (o.depth_scale != 0.0) dopt.depth_scale = o.depth_scale;
  dopt.load_color = load_color;
  return dopt;
}

std::vector<size_t> SelectFrames(const DatasetCliOptions& o, size_t size) {
  if (o.stride < 1 || o.stride > kMaxStride) {
    throw std::runtime_error("--stride must be an integer in 1.." + std::to_string(kMaxStride) +
                             " (got " + std::to_string(o.stride) + ")");
  }
  const auto [first, last] = ParseFrameRange(o.frames, size);
  std::vector<size_t> selected;
  for (size_t i = first; i < last; i += o.stride) selected.push_back(i);
  return selected;
}

}  // namespace strux::apps
