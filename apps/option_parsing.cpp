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

}  // namespace strux::apps
