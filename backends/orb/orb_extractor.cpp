#include "backends/orb/orb_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace strux::orb {
namespace {

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("orb." + field + ": " + what);
}

cv::Mat GrayOf(const ColorImage& color) {
  const cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<uint8_t*>(color.data.data()));
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  return gray;
}

/// Keeps at most `per_cell` of the strongest keypoints in every cell of a grid of `cell_px`
/// pixels, then the strongest overall up to `max_keep` (the grid spreads the budget).
std::vector<cv::KeyPoint> Distribute(std::vector<cv::KeyPoint> keypoints, int width, int height,
                                     int cell_px, int max_keep) {
  const int cols = std::max(1, (width + cell_px - 1) / cell_px);
  const int rows = std::max(1, (height + cell_px - 1) / cell_px);
  const int per_cell = std::max(1, (max_keep + cols * rows - 1) / (cols * rows)) + 1;
  std::sort(keypoints.begin(), keypoints.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  std::vector<int> used(static_cast<size_t>(cols * rows), 0);
  std::vector<cv::KeyPoint> kept, spare;
  for (const cv::KeyPoint& kp : keypoints) {
    const int c = std::clamp(static_cast<int>(kp.pt.x) / cell_px, 0, cols - 1);
    const int r = std::clamp(static_cast<int>(kp.pt.y) / cell_px, 0, rows - 1);
    int& n = used[static_cast<size_t>(r * cols + c)];
    (n++ < per_cell ? kept : spare).push_back(kp);
  }
  if (static_cast<int>(kept.size()) > max_keep) kept.resize(static_cast<size_t>(max_keep));
  for (size_t i = 0; i < spare.size() && static_cast<int>(kept.size()) < max_keep; ++i)
    kept.push_back(spare[i]);
  return kept;
}

/// Depth of the keypoint at (u, v): the nearest pixel's measurement, 0 outside the range.
double DepthAt(const DepthImage& depth, double u, double v, const SensorConfig& sensor) {
  const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
  if (depth.raw.width == 0 || x < 0 || y < 0 || x >= depth.raw.width || y >= depth.raw.height)
    return 0.0;
  const double z = depth.MetresAt(static_cast<size_t>(y) * depth.raw.width + x);
  return (z >= sensor.min_depth_m && z <= sensor.max_depth_m) ? z : 0.0;
}

slam::Descriptor DescriptorRow(const cv::Mat& descriptors, int row) {
  slam::Descriptor d{};
  std::memcpy(d.data(), descriptors.ptr<uint8_t>(row), sizeof(d));
  return d;
}

}  // namespace

void OrbConfig::Validate() const {
  Require(max_features >= 50 && max_features <= 100000, "max_features", "must be in [50, 100000]");
  Require(std::isfinite(scale_factor) && scale_factor > 1.0 && scale_factor <= 2.0, "scale_factor",
          "must be in (1, 2]");
  Require(levels >= 1 && levels <= 16, "levels", "must be in [1, 16]");
  Require(fast_threshold >= 1 && fast_threshold <= 255, "fast_threshold", "must be in [1, 255]");
  Require(std::isfinite(grid_cell_deg) && grid_cell_deg > 0.1 && grid_cell_deg <= 45.0,
          "grid_cell_deg", "must be in (0.1, 45] degrees");
}

slam::FeatureFrame ExtractOrbFeatures(const RgbdFrame& frame, const OrbConfig& config,
                                      const SensorConfig& sensor) {
  const ColorImage& color = frame.color;
  if (color.width == 0 || color.height == 0 || color.channels != 3)
    throw std::invalid_argument("ORB features need an RGB colour image");
  if (frame.depth.raw.width != 0 &&
      (frame.depth.raw.width != color.width || frame.depth.raw.height != color.height))
    throw std::invalid_argument("ORB features: colour and depth sizes differ");
  const cv::Mat gray = GrayOf(color);
  // Detect twice the budget (a low FAST threshold finds corners on weak texture too), then keep
  // a spread subset; descriptors are computed for the kept ones only.
  cv::Ptr<cv::ORB> orb =
      cv::ORB::create(2 * config.max_features, static_cast<float>(config.scale_factor),
                      config.levels, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, config.fast_threshold);
  std::vector<cv::KeyPoint> detected;
  orb->detect(gray, detected);
  std::vector<cv::KeyPoint> keypoints =
      Distribute(std::move(detected), color.width, color.height,
                 frame.camera.PixelsForAngle(config.grid_cell_deg), config.max_features);
  cv::Mat descriptors;
  orb->compute(gray, keypoints, descriptors);
  slam::FeatureFrame out;
  out.scale_factor = config.scale_factor;
  out.levels = config.levels;
  out.camera = frame.camera;
  out.keypoints.reserve(keypoints.size());
  out.descriptors.reserve(keypoints.size());
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    const cv::KeyPoint& kp = keypoints[static_cast<size_t>(i)];
    slam::Keypoint k;
    k.uv = {kp.pt.x, kp.pt.y};
    k.octave = kp.octave;
    k.angle_deg = kp.angle;
    k.response = kp.response;
    k.depth_m = DepthAt(frame.depth, kp.pt.x, kp.pt.y, sensor);
    out.keypoints.push_back(k);
    out.descriptors.push_back(DescriptorRow(descriptors, i));
  }
  return out;
}

}  // namespace strux::orb
