#pragma once
/// \file geometry_labels.hpp
/// Labels and up from geometry alone: the per-frame up estimate from labelled planes
/// (EstimateUp) and the labelling of planes by their angle to up (LabelFromGeometry, the `none`
/// ablation). The validator (structural_validation.hpp) checks these labels afterwards.

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::components {

/// Where the up direction of a frame came from.
enum class UpSource {
  kGiven,    ///< Known gravity (the dataset's, through the pose, or --gravity).
  kWorld,    ///< The sequence's world-frame estimate (GravityTracker), through the pose.
  kFloor,    ///< This frame's horizontal planes (floor, desk, ceiling).
  kWalls,    ///< This frame's walls.
  kCarried,  ///< Carried from earlier frames (GravityTracker; this frame had no clear evidence).
  kPrior,    ///< Camera -y: nothing better.
};

/// Up (= -gravity) in the camera frame.
struct UpEstimate {
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();  ///< Unit vector, camera frame.
  UpSource source = UpSource::kPrior;                  ///< How it was found.
};

/// Estimates up in the camera frame from labelled candidates: the normal of the largest floor
/// within `prior_tol_deg` of the prior (camera -y), else the common perpendicular of two walls,
/// else the prior projected onto the one wall, else the prior itself. Walls count when their
/// normal is within `prior_tol_deg` of perpendicular to the prior.
UpEstimate EstimateUp(const std::vector<DetectedPlane>& planes,
                      const std::vector<Candidate>& candidates, double prior_tol_deg);

/// Labels from geometry alone (the `none` ablation): normals within `tol_deg` of `up_cam` ->
/// floor, of -up -> ceiling, of horizontal -> wall; the rest are rejected as kOblique.
struct GeometryLabels {
  std::vector<Candidate> candidates;    ///< Labelled planes (score = 1 - angle / tol).
  std::vector<RejectedPlane> rejected;  ///< Oblique planes.
};
/// See GeometryLabels. `up_cam` is a unit vector in the camera frame.
GeometryLabels LabelFromGeometry(const std::vector<DetectedPlane>& planes,
                                 const Eigen::Vector3d& up_cam, double tol_deg);

/// Angle between two unit vectors, degrees.
double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace strux::components

namespace strux {
template <>
struct EnumNames<components::UpSource> {
  using U = components::UpSource;
  static constexpr std::array<std::pair<U, const char*>, 6> kTable{{{U::kGiven, "given"},
                                                                    {U::kWorld, "world"},
                                                                    {U::kFloor, "floor"},
                                                                    {U::kWalls, "walls"},
                                                                    {U::kCarried, "carried"},
                                                                    {U::kPrior, "prior"}}};
};
}  // namespace strux
