#pragma once
/// \file matching.hpp
/// Feature matching for tracking: map points projected into a frame and matched to the
/// keypoints around their projection (the local-map search of ORB-SLAM), and brute-force
/// descriptor matching with a ratio test (relocalisation and recovery).

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "strux/slam/features.hpp"

namespace strux::slam {

/// A map point offered to MatchByProjection.
struct MatchCandidate {
  int point_id = -1;                                  ///< Map point id.
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< Position, world frame, metres.
  Descriptor descriptor{};                            ///< Its descriptor.
};

/// Thresholds of descriptor matching.
struct MatchConfig {
  double radius_px = 8.0;         ///< Search radius at octave 0, pixels (scaled per octave).
  int max_distance = 64;          ///< Largest Hamming distance accepted, bits.
  double ratio = 0.85;            ///< Best must be below ratio x second best (distinct candidates).
  double max_depth_ratio = 0.25;  ///< Predicted vs measured depth may differ by this fraction.

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("radius_px", self.radius_px);
    v("max_distance", self.max_distance);
    v("ratio", self.ratio);
    v("max_depth_ratio", self.max_depth_ratio);
  }
};

/// Keypoint indices bucketed by pixel cell, for radius queries.
class KeypointGrid {
 public:
  /// Buckets `frame`'s keypoints in cells of `cell_px` pixels.
  explicit KeypointGrid(const FeatureFrame& frame, int cell_px = 16);
  /// Keypoints within `radius_px` of `uv`.
  void Query(const Eigen::Vector2d& uv, double radius_px, std::vector<int>* out) const;

 private:
  const FeatureFrame* frame_;
  int cell_px_, cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

/// Matches `candidates` to `frame`'s keypoints by projecting them with T_camera_world: per
/// candidate, the keypoint of smallest Hamming distance within the radius (and with a depth
/// consistent with the prediction, where the keypoint has one), passing the ratio test. A
/// keypoint keeps its best candidate only. Returns the map point id per keypoint (-1: none).
std::vector<int> MatchByProjection(const FeatureFrame& frame, const KeypointGrid& grid,
                                   const Eigen::Isometry3d& T_camera_world,
                                   const std::vector<MatchCandidate>& candidates,
                                   const MatchConfig& config);

/// Brute-force matches of `query` descriptors to `train` descriptors: (query index, train
/// index) pairs whose best distance is <= max_distance and below ratio x the second best, each
/// train index used once (the closer query wins).
std::vector<std::pair<int, int>> MatchDescriptors(const std::vector<Descriptor>& query,
                                                  const std::vector<Descriptor>& train,
                                                  const MatchConfig& config);

}  // namespace strux::slam
