#pragma once
/// \file association.hpp
/// Whether a per-frame observation (or another map component) lies on the same physical plane
/// as a map component: normals within `max_angle_deg` (opposite faces of a partition never
/// match), offsets within a noise-scaled tolerance, and extents close enough in the plane.
///
/// Offsets are not compared as raw d (a 1 deg tilt moves d by 9 cm at 5 m from the origin):
/// the test takes point-to-plane distances at anchor points on the surfaces themselves, the
/// observation's centroid to the component's plane and the component's point nearest to that
/// centroid to the observation's plane. The tolerance max(min_offset_tol_m, offset_sigmas *
/// sqrt(sigma_a^2 + sigma_b^2)), clamped to max_offset_tol_m, uses the component's honest
/// spread (the scatter of its matched observations about it: pose and depth errors of cm), not
/// the least-squares sigma of its millions of points.

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>

#include "strux/mapping/map_types.hpp"

namespace strux::mapping {

/// Configuration of the plane association test (part of ComponentMapConfig).
struct AssociationConfig {
  double max_angle_deg = 10.0;     ///< Normals within this angle, degrees.
  double min_offset_tol_m = 0.05;  ///< Offset tolerance never below this, metres.
  double offset_sigmas = 3.0;      ///< Tolerance = this many combined sigmas ...
  double max_offset_tol_m = 0.15;  ///< ... clamped to this, metres.
  double wall_max_gap_m = 1.2;     ///< Non-horizontal labels: max in-plane gap between an
                                   ///< observation's footprint and the segments, metres.
  double floor_max_gap_m = 1e6;    ///< Floors and ceilings: the same (very large: one floor
                                   ///< plane is one component however far apart its pieces).

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("AssociationConfig.") + what);
    };
    if (!(max_angle_deg > 0.0 && max_angle_deg < 90.0)) fail("max_angle_deg: must be in (0, 90)");
    if (!(min_offset_tol_m > 0.0)) fail("min_offset_tol_m: must be > 0 m");
    if (!(offset_sigmas > 0.0)) fail("offset_sigmas: must be > 0");
    if (!(max_offset_tol_m >= min_offset_tol_m))
      fail("max_offset_tol_m: must be >= min_offset_tol_m");
    if (!(wall_max_gap_m >= 0.0)) fail("wall_max_gap_m: must be >= 0 m");
    if (!(floor_max_gap_m >= 0.0)) fail("floor_max_gap_m: must be >= 0 m");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("max_angle_deg", self.max_angle_deg);
    v("min_offset_tol_m", self.min_offset_tol_m);
    v("offset_sigmas", self.offset_sigmas);
    v("max_offset_tol_m", self.max_offset_tol_m);
    v("wall_max_gap_m", self.wall_max_gap_m);
    v("floor_max_gap_m", self.floor_max_gap_m);
  }
};

/// Offset tolerance for two surfaces with offset sigmas `sigma_a_m`, `sigma_b_m`, metres.
double OffsetTolerance(const AssociationConfig& config, double sigma_a_m, double sigma_b_m);

/// The extent gap allowed for a component labelled `label`, metres.
double MaxGap(const AssociationConfig& config, SemanticClass label);

/// Centroid of an observation's inliers (footprint mean, or the plane's foot point, when it has
/// no statistics), world frame, metres.
Eigen::Vector3d ObservationCentroid(const Observation& obs);

/// Cost (>= 0, lower is better) of explaining `obs` (centroid `obs_centroid`, world) by `comp`,
/// whose offset spread is `comp_sigma_m`; std::nullopt when they are not one plane. Labels are
/// not compared (the caller decides what a match means); the gap limit is that of comp.label.
std::optional<double> MatchObservation(const Observation& obs, const Eigen::Vector3d& obs_centroid,
                                       const MapComponent& comp, double comp_sigma_m,
                                       const AssociationConfig& config);

/// The same test between two map components (reassociation); labels are not compared.
std::optional<double> MatchComponents(const MapComponent& a, double sigma_a_m,
                                      const MapComponent& b, double sigma_b_m,
                                      const AssociationConfig& config);

}  // namespace strux::mapping
