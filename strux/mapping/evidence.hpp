#pragma once
/// \file evidence.hpp
/// Temporal evidence of map components: "should it have been visible in this frame" from the
/// frame's coarse depth grid, and the output filter (seen often enough, mostly with its label,
/// not mostly missed when in view). The cupboard front the segmentation called wall once, a
/// reflection seen in one frame, a wall that is not there when the camera looks again: kept in
/// the map's memory, dropped from its output.

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/mapping/map_types.hpp"

namespace strux::mapping {

/// Configuration of the evidence counts and the output filter (part of ComponentMapConfig).
struct EvidenceConfig {
  int min_observations = 3;          ///< Output needs this many observing frames.
  double min_label_fraction = 0.5;   ///< ... observations / (observations + other votes).
  double max_missed_fraction = 0.7;  ///< ... and missed / (observations + missed) <= this.
  /// ... and seen_through / (observations + seen_through) <= this: a surface that views show
  /// to be empty space (their depth lies behind it) is not there (a phantom plane across a
  /// room from mixed depth, a reflection).
  double max_seen_through_fraction = 0.3;
  double min_depth_m = 0.3;           ///< Samples nearer than this are not visible, metres.
  double max_view_angle_deg = 75.0;   ///< Samples seen more obliquely are not visible, degrees.
  double occlusion_margin_m = 0.1;    ///< Grid depth this much in front of a sample occludes it,
  double occlusion_sigmas = 3.0;      ///< ... or this many of the component's offset sigmas.
  double min_visible_fraction = 0.6;  ///< Share of a component's samples visible to count it
                                      ///< missed when it was not observed.
  int samples_per_segment = 5;        ///< Centroid plus interior points per segment.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("EvidenceConfig.") + what);
    };
    if (min_observations < 1) fail("min_observations: must be >= 1");
    if (!(min_label_fraction >= 0.0 && min_label_fraction <= 1.0))
      fail("min_label_fraction: must be in [0, 1]");
    if (!(max_missed_fraction >= 0.0 && max_missed_fraction <= 1.0))
      fail("max_missed_fraction: must be in [0, 1]");
    if (!(max_seen_through_fraction >= 0.0 && max_seen_through_fraction <= 1.0))
      fail("max_seen_through_fraction: must be in [0, 1]");
    if (!(min_depth_m >= 0.0)) fail("min_depth_m: must be >= 0 m");
    if (!(max_view_angle_deg > 0.0 && max_view_angle_deg < 90.0))
      fail("max_view_angle_deg: must be in (0, 90)");
    if (!(occlusion_margin_m >= 0.0)) fail("occlusion_margin_m: must be >= 0 m");
    if (!(occlusion_sigmas >= 0.0)) fail("occlusion_sigmas: must be >= 0");
    if (!(min_visible_fraction > 0.0 && min_visible_fraction <= 1.0))
      fail("min_visible_fraction: must be in (0, 1]");
    if (samples_per_segment < 1 || samples_per_segment > 64)
      fail("samples_per_segment: must be in [1, 64]");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("min_observations", self.min_observations);
    v("min_label_fraction", self.min_label_fraction);
    v("max_missed_fraction", self.max_missed_fraction);
    v("max_seen_through_fraction", self.max_seen_through_fraction);
    v("min_depth_m", self.min_depth_m);
    v("max_view_angle_deg", self.max_view_angle_deg);
    v("occlusion_margin_m", self.occlusion_margin_m);
    v("occlusion_sigmas", self.occlusion_sigmas);
    v("min_visible_fraction", self.min_visible_fraction);
    v("samples_per_segment", self.samples_per_segment);
  }
};

/// World sample points of `comp`: per segment its vertex mean and samples_per_segment - 1
/// points 60% of the way from it toward evenly spaced vertices (inside the convex segment).
std::vector<Eigen::Vector3d> SamplePoints(const MapComponent& comp, int samples_per_segment);

/// Share in [0, 1] of `comp`'s sample points visible in `grid` from the camera pose
/// `T_world_camera` (camera x right, y down, z forward): inside the grid, min_depth_m < z <
/// grid.max_depth_m, the plane facing the camera within max_view_angle_deg, and the grid depth
/// there not in front of the sample by more than max(occlusion_margin_m, occlusion_sigmas *
/// sigma_m) (no depth: not visible). 0 for an empty grid or a component without segments.
double VisibleFraction(const MapComponent& comp, double sigma_m, const VisibilityGrid& grid,
                       const Eigen::Isometry3d& T_world_camera, const EvidenceConfig& config);

/// Shares in [0, 1] of a component's sample points in one view.
struct ComponentView {
  double visible = 0.0;       ///< Visible (VisibleFraction).
  double seen_through = 0.0;  ///< Visible, with the grid depth behind the sample by more than
                              ///< the occlusion margin: the view saw through the surface.
};

/// VisibleFraction and the seen-through share in one pass.
ComponentView ViewOf(const MapComponent& comp, double sigma_m, const VisibilityGrid& grid,
                     const Eigen::Isometry3d& T_world_camera, const EvidenceConfig& config);

/// The output filter: enough observations; label, missed and seen-through fractions within
/// their limits.
bool IsReliable(const MapComponent& comp, const EvidenceConfig& config);

}  // namespace strux::mapping
