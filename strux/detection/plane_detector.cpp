/// \file plane_detector.cpp
/// Config validation, input checks and dispatch of the geometric estimator.

#include "strux/detection/plane_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "strux/detection/detector_internal.hpp"

namespace strux::detection {

namespace {

void Require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument("PlaneDetectorConfig." + field + ": " + why);
}

bool Finite(double x) { return std::isfinite(x); }

}  // namespace

void PreprocessConfig::Validate() const {
  Require(Finite(sample_angle_deg) && sample_angle_deg > 0.0 && sample_angle_deg <= 5.0,
          "preprocess.sample_angle_deg", "must be in (0, 5] degrees");
  Require(Finite(voxel_size_m) && voxel_size_m >= 0.0, "preprocess.voxel_size_m",
          "must be >= 0 (0 = off)");
}

void OrganizedConfig::Validate() const {
  Require(cell_size_samples >= 2 && cell_size_samples <= 64, "organized.cell_size_samples",
          "must be in [2, 64]");
  Require(Finite(min_valid_fraction) && min_valid_fraction > 0.0 && min_valid_fraction <= 1.0,
          "organized.min_valid_fraction", "must be in (0, 1]");
  Require(Finite(planarity_sigma_factor) && planarity_sigma_factor > 0.0,
          "organized.planarity_sigma_factor", "must be > 0");
  Require(Finite(merge_angle_deg) && merge_angle_deg > 0.0 && merge_angle_deg < 90.0,
          "organized.merge_angle_deg", "must be in (0, 90)");
  Require(Finite(merge_offset_m) && merge_offset_m >= 0.0, "organized.merge_offset_m",
          "must be >= 0");
  Require(Finite(merge_sigma_factor) && merge_sigma_factor >= 0.0 &&
              (merge_sigma_factor > 0.0 || merge_offset_m > 0.0),
          "organized.merge_sigma_factor", "must be >= 0, and > 0 when merge_offset_m is 0");
  Require(Finite(region_merge_angle_deg) && region_merge_angle_deg >= 0.0 &&
              region_merge_angle_deg < 90.0,
          "organized.region_merge_angle_deg", "must be in [0, 90)");
  Require(Finite(region_merge_offset_m) && region_merge_offset_m >= 0.0,
          "organized.region_merge_offset_m", "must be >= 0");
  Require(Finite(region_merge_sigma_factor) && region_merge_sigma_factor >= 0.0,
          "organized.region_merge_sigma_factor", "must be >= 0");
  Require(Finite(refine_sigma_factor) && refine_sigma_factor > 0.0, "organized.refine_sigma_factor",
          "must be > 0");
  Require(Finite(complete_sigma_factor) && complete_sigma_factor > 0.0,
          "organized.complete_sigma_factor", "must be > 0");
  Require(refit_irls_passes >= 0 && refit_irls_passes <= 10, "organized.refit_irls_passes",
          "must be in [0, 10]");
  Require(Finite(refit_sigma_factor) && refit_sigma_factor > 0.0, "organized.refit_sigma_factor",
          "must be > 0");
  Require(min_region_cells >= 1, "organized.min_region_cells", "must be >= 1");
  Require(Finite(min_plane_area_deg2) && min_plane_area_deg2 > 0.0 && min_plane_area_deg2 < 10000.0,
          "organized.min_plane_area_deg2", "must be in (0, 10000) square degrees");
}

void RansacConfig::Validate() const {
  Require(Finite(distance_threshold_m) && distance_threshold_m > 0.0, "ransac.distance_threshold_m",
          "must be > 0");
  Require(max_iterations >= 1, "ransac.max_iterations", "must be >= 1");
  Require(Finite(confidence) && confidence > 0.0 && confidence < 1.0, "ransac.confidence",
          "must be in (0, 1)");
  Require(max_planes >= 1, "ransac.max_planes", "must be >= 1");
  Require(min_inliers >= 3, "ransac.min_inliers", "must be >= 3");
  Require(score_sample_size == 0 || score_sample_size >= 16, "ransac.score_sample_size",
          "must be 0 (all points) or >= 16");
  Require(local_sampling_radius >= 0, "ransac.local_sampling_radius", "must be >= 0 (0 = off)");
  Require(connectivity_radius >= 1 && connectivity_radius <= 8, "ransac.connectivity_radius",
          "must be in [1, 8]");
  Require(Finite(connectivity_max_gap_m) && connectivity_max_gap_m > 0.0,
          "ransac.connectivity_max_gap_m", "must be > 0");
  Require(max_refits >= 1 && max_refits <= 20, "ransac.max_refits", "must be in [1, 20]");
  Require(refit_irls_passes >= 0 && refit_irls_passes <= 10, "ransac.refit_irls_passes",
          "must be in [0, 10]");
  Require(Finite(refit_sigma_factor) && refit_sigma_factor > 0.0, "ransac.refit_sigma_factor",
          "must be > 0");
}

void PlaneDetectorConfig::Validate() const {
  Require(method == Method::kOrganized || method == Method::kRansac, "method", "unknown method");
  preprocess.Validate();
  organized.Validate();
  ransac.Validate();
}

struct PlaneDetector::Scratch {
  internal::OrganizedScratch organized;
  internal::RansacScratch ransac;
};

PlaneDetector::PlaneDetector(const PlaneDetectorConfig& config, const SensorConfig& sensor)
    : config_(config), sensor_(sensor), scratch_(std::make_unique<Scratch>()) {
  config_.Validate();
  sensor_.Validate();
}

PlaneDetector::~PlaneDetector() = default;
PlaneDetector::PlaneDetector(const PlaneDetector& other)
    : config_(other.config_), sensor_(other.sensor_), scratch_(std::make_unique<Scratch>()) {}
PlaneDetector& PlaneDetector::operator=(const PlaneDetector& other) {
  if (this != &other) {
    config_ = other.config_;
    sensor_ = other.sensor_;
    scratch_ = std::make_unique<Scratch>();
  }
  return *this;
}
PlaneDetector::PlaneDetector(PlaneDetector&&) noexcept = default;
PlaneDetector& PlaneDetector::operator=(PlaneDetector&&) noexcept = default;

PlaneDetectionResult PlaneDetector::Detect(const DepthImage& depth, const PinholeCamera& camera) {
  camera.Validate();
  if (camera.width != depth.width() || camera.height != depth.height()) {
    throw std::invalid_argument("PlaneDetector::Detect: camera is " + std::to_string(camera.width) +
                                "x" + std::to_string(camera.height) + " but depth is " +
                                std::to_string(depth.width()) + "x" +
                                std::to_string(depth.height()));
  }
  if (depth.raw.channels != 1 || depth.raw.data.size() != depth.raw.pixels()) {
    throw std::invalid_argument("PlaneDetector::Detect: depth must have one channel");
  }
  if (!(depth.depth_scale > 0.0) || !std::isfinite(depth.depth_scale)) {
    throw std::invalid_argument("PlaneDetector::Detect: depth_scale must be > 0, got " +
                                std::to_string(depth.depth_scale));
  }
  if (!scratch_) scratch_ = std::make_unique<Scratch>();  // moved-from instance
  PlaneDetectionResult result;
  result.width = depth.width();
  result.height = depth.height();
  result.stride_px = camera.PixelsForAngle(config_.preprocess.sample_angle_deg);
  if (depth.empty()) return result;
  result.planes = config_.method == Method::kOrganized
                      ? internal::DetectOrganized(depth, camera, config_.preprocess,
                                                  config_.organized, sensor_, scratch_->organized)
                      : internal::DetectRansac(depth, camera, config_.preprocess, config_.ransac,
                                               sensor_, scratch_->ransac);
  // Largest first; ties broken by offset so the order is deterministic.
  std::stable_sort(result.planes.begin(), result.planes.end(),
                   [](const DetectedPlane& a, const DetectedPlane& b) {
                     return a.inlier_pixels.size() > b.inlier_pixels.size();
                   });
  for (size_t i = 0; i < result.planes.size(); ++i) result.planes[i].id = static_cast<int>(i);
  return result;
}

}  // namespace strux::detection
