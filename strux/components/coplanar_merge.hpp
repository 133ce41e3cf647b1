#pragma once
/// \file coplanar_merge.hpp
/// Post-processing, after structural validation: one component per physical plane per frame.
/// The detector reports one wall as several planes when a door, a chair, a plant or a specular
/// stripe splits its visible area, and one floor as several pieces around furniture. Validated
/// components of one label on one plane (normals within merge_angle_deg; each centroid within
/// merge_offset_m + merge_offset_sigmas sigma(z) of the other's plane, z its depth) become one
/// component: merged plane statistics, one refit, and the union of the pieces as its mask.

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/sensor.hpp"

namespace strux::components {

/// Which components merge, and the coplanarity test (part of ValidationConfig).
struct CoplanarMergeOptions {
  bool floors = true;          ///< Merge floor pieces.
  bool walls = true;           ///< Merge wall pieces (either side of a door, a chair).
  double angle_deg = 4.0;      ///< Normals within this angle, degrees.
  double offset_m = 0.02;      ///< Centroid-to-plane distance allowed at zero noise, m.
  double offset_sigmas = 3.0;  ///< ... plus this many sigma(z) at the centroid's depth.

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("floors", self.floors);
    v("walls", self.walls);
    v("angle_deg", self.angle_deg);
    v("offset_m", self.offset_m);
    v("offset_sigmas", self.offset_sigmas);
  }
};

/// True when the plane pieces (plane_a, centroid_a) and (plane_b, centroid_b) (camera frame,
/// metres) are one plane under `options` and the sensor's noise.
bool Coplanar(const Plane& plane_a, const Eigen::Vector3d& centroid_a, const Plane& plane_b,
              const Eigen::Vector3d& centroid_b, const CoplanarMergeOptions& options,
              const DepthNoiseModel& noise);

/// Merges the coplanar components of one label (see the file comment), largest first; the
/// merged component keeps the largest piece as plane_index and lists all in plane_indices, its
/// plane is the fit of the pieces' summed PlaneStats (planes[i].stats), and its world plane is
/// recomputed when `T_world_camera` is given. The result is sorted by plane_index.
std::vector<Component> MergeCoplanarComponents(
    const std::vector<DetectedPlane>& planes, std::vector<Component> components,
    const CoplanarMergeOptions& options, const DepthNoiseModel& noise,
    const std::optional<Eigen::Isometry3d>& T_world_camera);

}  // namespace strux::components
