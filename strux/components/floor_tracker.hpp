#pragma once
/// \file floor_tracker.hpp
/// The floor reference of a posed sequence (paper, stage 4: floors must not lie more than a step
/// above the floor): a robust estimate of the floor height that many frames support, that one
/// outlier cannot move and that follows slow drift.
///
/// Why not the lowest floor seen so far: one accepted "floor" a few decimetres too low (depth
/// distortion at range, a reflection, a pose error) would then become the floor, and every real
/// floor after it would sit "above the floor". Instead every horizontal candidate of every posed
/// frame votes into a height histogram with its support; votes decay with a half-life in frames
/// (drift), and the reference is the lowest mode of the histogram that enough frames support and
/// that holds a share of the strongest mode's support (a low outlier seen once is neither; the
/// real floor below a table that fills the view is both).

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/plane.hpp"

namespace strux::components {

/// Configuration of FloorTracker.
struct FloorTrackerConfig {
  double band_m = 0.05;               ///< Votes within this of a height support it, metres
                                      ///< (real sequences drift and distort by several cm).
  double bin_m = 0.01;                ///< Height histogram bin, metres.
  double min_support_frames = 3.0;    ///< A mode needs this many (decayed) frames' votes.
  double min_support_fraction = 0.1;  ///< ... and this share of the strongest mode's support.
  double half_life_frames = 300.0;    ///< Votes halve after this many posed frames (0: never).

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("FloorTrackerConfig.") + what);
    };
    if (!(band_m > 0.0 && band_m < 1.0)) fail("band_m: must be in (0, 1) m");
    if (!(bin_m > 0.0 && bin_m <= band_m)) fail("bin_m: must be in (0, band_m]");
    if (!(min_support_frames >= 1.0)) fail("min_support_frames: must be >= 1");
    if (!(min_support_fraction > 0.0 && min_support_fraction <= 1.0))
      fail("min_support_fraction: must be in (0, 1]");
    if (!(half_life_frames >= 0.0)) fail("half_life_frames: must be >= 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("band_m", self.band_m);
    v("bin_m", self.bin_m);
    v("min_support_frames", self.min_support_frames);
    v("min_support_fraction", self.min_support_fraction);
    v("half_life_frames", self.half_life_frames);
  }
};

/// One horizontal, upward-facing candidate of a frame: its height, its support and its plane.
struct FloorObservation {
  double height_m = 0.0;  ///< Height along world up of the plane's centroid, metres.
  double weight = 1.0;    ///< Support in (0, 1]: the plane's share of the frame's floor inliers.
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();   ///< Unit normal, up, world frame.
  Eigen::Vector3d centroid_world = Eigen::Vector3d::Zero();  ///< Centroid, world frame, metres.
};

/// Robust floor height of a posed sequence (see the file comment). Single-threaded; memory is
/// bounded by the height range of the recent votes.
class FloorTracker {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit FloorTracker(const FloorTrackerConfig& config = {});
  /// Folds in the candidates of one posed frame (an empty list still ages the votes).
  void Update(const std::vector<FloorObservation>& observations);
  /// The floor height (world up coordinate, metres); std::nullopt until a mode is supported.
  std::optional<double> Reference() const { return reference_; }
  /// The floor plane of that mode (world frame, normal up): the support-weighted mean normal and
  /// centroid of its votes. A real world floor is not exactly perpendicular to a dataset's
  /// gravity (redkitchen: 1-4 deg), so the floor is predicted from this, not from the height.
  std::optional<Plane> ReferencePlane() const { return reference_plane_; }
  /// Forgets the sequence.
  void Reset();

 private:
  struct Bin {
    double weight = 0.0;  ///< Sum of scaled vote weights.
    double height = 0.0;  ///< Sum of scaled weight x height.
    double frames = 0.0;  ///< Sum of scaled frame counts (a frame votes once per bin).
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< Sum of scaled weight x normal.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< Sum of scaled weight x centroid.
  };
  void Rescale();
  void FindReference();

  FloorTrackerConfig config_;
  std::map<int64_t, Bin> bins_;  ///< Height bin index -> votes (scaled by scale_).
  double scale_ = 1.0;           ///< Current weight of a new vote (grows instead of decaying all).
  std::optional<double> reference_;
  std::optional<Plane> reference_plane_;
};

}  // namespace strux::components
