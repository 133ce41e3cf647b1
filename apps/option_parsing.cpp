/// \file option_parsing.cpp
/// The --frames, --intrinsics and --gravity parsers.
#include "apps/option_parsing.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace strux::apps {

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
  return {v[0], v[1], v[2], v[3]};
}

std::pair<size_t, size_t> ParseFrameRange(const std::string& text, size_t size) {
  if (text.empty()) return {0, size};
  const auto colon = text.find(':');
  auto parse = [&](const std::string& s, size_t fallback) -> size_t {
    if (s.empty()) return fallback;
    if (!std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); })) {
      throw std::runtime_error("--frames '" + text + "': expected A:B with non-negative integers");
    }
    return static_cast<size_t>(std::stoull(s));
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
  sub->add_option("--stride", o.stride, "Process every K-th frame of the range")
      ->check(CLI::PositiveNumber);
  sub->add_option("--intrinsics", o.intrinsics, "Override intrinsics: fx,fy,cx,cy (pixels)");
  sub->add_option("--depth-scale", o.depth_scale, "Override raw depth units per metre")
      ->check(CLI::PositiveNumber);
}

io::DatasetOptions ReaderOptions(const DatasetCliOptions& o, bool load_color) {
  io::DatasetOptions dopt;
  if (!o.intrinsics.empty()) dopt.intrinsics = ParseIntrinsics(o.intrinsics);
  if (o.depth_scale != 0.0) dopt.depth_scale = o.depth_scale;
  dopt.load_color = load_color;
  return dopt;
}

std::vector<size_t> SelectFrames(const DatasetCliOptions& o, size_t size) {
  if (o.stride == 0) throw std::runtime_error("--stride must be >= 1");
  const auto [first, last] = ParseFrameRange(o.frames, size);
  std::vector<size_t> selected;
  for (size_t i = first; i < last; i += o.stride) selected.push_back(i);
  return selected;
}

}  // namespace strux::apps
