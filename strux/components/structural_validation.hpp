#pragma once
/// \file structural_validation.hpp
/// Stage 4 of the paper (post-processing), "dangling removal and structural validation":
///   1. RemoveDangling: only walls and floors of at least min_area_m2, not seen edge-on, stay;
///   2. CheckFloorCandidates: floors horizontal, facing up and below the camera (by the camera
///      height prior until the sequence's floor is known);
///   3. ChooseFloorReference: the floor height (known camera height, the FloorTracker's
///      reference of a posed sequence, else the frame's own well-supported lowest floor);
///   4. AcceptFloors: floors more than a step above it (tables, counters) or far below it
///      (reflections, distorted far planes) are rejected;
///   5. CheckWalls: walls vertical and perpendicular to the frame's floor;
///   6. MergeCoplanarComponents (coplanar_merge.hpp): one component per plane.
/// Labels and up from geometry alone are in geometry_labels.hpp, the sequence's floor height in
/// floor_tracker.hpp.

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/components/coplanar_merge.hpp"
#include "strux/components/floor_tracker.hpp"
#include "strux/components/geometry_labels.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/sensor.hpp"

namespace strux::components {

/// Configuration of StructuralValidator (and of the geometry-only labelling).
struct ValidationConfig {
  double floor_tol_deg = 10.0;          ///< Floor normal within this angle of up, degrees.
  double wall_tol_deg = 10.0;           ///< Wall normal within this angle of horizontal, degrees.
  double perpendicular_tol_deg = 12.0;  ///< Wall vs this frame's floor: 90 deg within this.
  double step_height_m = 0.25;          ///< A horizontal plane this far above the floor is not
                                        ///< a floor (table, bed, counter), metres.
  double max_below_floor_m = 0.15;      ///< Nor is one this far below it (a reflection, a
                                        ///< distorted far plane), metres.
  /// Camera height prior: until the sequence's floor is known, a floor lies at least this far
  /// below the camera, metres. 0.9 m suits hand-held cameras (held at 1.1-1.7 m: a table top at
  /// 0.75 m is then 0.35-0.95 m below); set it lower for robots and low scans.
  double min_floor_below_camera_m = 0.9;
  double camera_height_m = 0.0;  ///< Known camera height above the floor, metres (0: use the
                                 ///< floor tracker / the frame's floors instead).
  double min_area_m2 = 0.0;      ///< Smallest plane extent (major x minor side) of a
                                 ///< component, m^2 (0 = any size).
  /// A plane whose normal makes more than this angle with the viewing ray to its centroid is
  /// seen edge-on and is no component, degrees. Planes through the camera centre (depth-edge
  /// flying pixels) sit at 85-90 deg; walls and floors that the sensor can measure stay below
  /// 75 deg on the strux synth presets.
  double max_view_angle_deg = 80.0;
  double frame_floor_min_share = 0.25;   ///< Unposed: the floor is the lowest candidate with this
                                         ///< share of the best-supported one's inliers.
  CoplanarMergeOptions merge;            ///< One component per plane (coplanar_merge.hpp).
  double geometry_label_tol_deg = 30.0;  ///< `none`: planes within this of horizontal/vertical
                                         ///< become floor/wall candidates (then validated).
  double gravity_prior_tol_deg = 45.0;   ///< Gravity estimation: planes within this of the prior
                                         ///< (camera y axis down) may define up, degrees.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("ValidationConfig.") + what);
    };
    for (double a : {floor_tol_deg, wall_tol_deg, perpendicular_tol_deg, geometry_label_tol_deg,
                     gravity_prior_tol_deg}) {
      if (!(a > 0.0 && a < 90.0)) fail("angle tolerances must be in (0, 90) deg");
    }
    if (!(step_height_m > 0.0)) fail("step_height_m: must be > 0");
    if (!(max_below_floor_m > 0.0)) fail("max_below_floor_m: must be > 0");
    if (!(min_floor_below_camera_m >= 0.0 && min_floor_below_camera_m < 10.0))
      fail("min_floor_below_camera_m: must be in [0, 10) m");
    if (!(camera_height_m >= 0.0 && camera_height_m < 100.0))
      fail("camera_height_m: must be in [0, 100) m");
    if (!(min_area_m2 >= 0.0)) fail("min_area_m2: must be >= 0");
    if (!(max_view_angle_deg > 0.0 && max_view_angle_deg <= 90.0))
      fail("max_view_angle_deg: must be in (0, 90] deg (90 = off)");
    if (!(frame_floor_min_share > 0.0 && frame_floor_min_share <= 1.0))
      fail("frame_floor_min_share: must be in (0, 1]");
    if (!(merge.angle_deg > 0.0 && merge.angle_deg < 90.0))
      fail("merge.angle_deg: must be in (0, 90)");
    if (!(merge.offset_m >= 0.0 && merge.offset_sigmas >= 0.0 &&
          merge.offset_m + merge.offset_sigmas > 0.0))
      fail("merge.offset_m / merge.offset_sigmas: must be >= 0, not both 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("floor_tol_deg", self.floor_tol_deg);
    v("wall_tol_deg", self.wall_tol_deg);
    v("perpendicular_tol_deg", self.perpendicular_tol_deg);
    v("step_height_m", self.step_height_m);
    v("max_below_floor_m", self.max_below_floor_m);
    v("min_floor_below_camera_m", self.min_floor_below_camera_m);
    v("camera_height_m", self.camera_height_m);
    v("min_area_m2", self.min_area_m2);
    v("max_view_angle_deg", self.max_view_angle_deg);
    v("frame_floor_min_share", self.frame_floor_min_share);
    v("merge", self.merge);
    v("geometry_label_tol_deg", self.geometry_label_tol_deg);
    v("gravity_prior_tol_deg", self.gravity_prior_tol_deg);
  }
};

/// True when `plane` is seen edge-on: the angle between its normal and the viewing ray to its
/// centroid exceeds `max_view_angle_deg` (>= 90: never).
bool IsEdgeOn(const DetectedPlane& plane, double max_view_angle_deg);

/// Per-frame inputs of the validator besides the planes.
struct ValidationContext {
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();  ///< Up in the camera frame, unit.
  std::optional<Eigen::Isometry3d> T_world_camera;     ///< Pose, when known.
  std::optional<Eigen::Vector3d> up_world;  ///< Up in the world frame (needed for heights in the
                                            ///< world; with a pose but none: R * up_cam).
  std::optional<double> floor_reference_m;  ///< FloorTracker::Reference() of a posed sequence
                                            ///< (world up coordinate), when it has one.
};

/// Output of StructuralValidator::Validate.
struct ValidationResult {
  std::vector<Component> components;     ///< Walls and floors that passed.
  std::vector<RejectedPlane> rejected;   ///< Everything else, with reasons.
  std::optional<double> floor_height_m;  ///< Floor reference used (world up coordinate when
                                         ///< posed, else relative to the camera centre).
  std::vector<FloorObservation> floor_observations;  ///< Horizontal candidates below the camera
                                                     ///< (for FloorTracker::Update when posed).
};

/// Heights along up of one frame: the world up coordinate when posed, else relative to the
/// camera centre.
struct HeightFrame {
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();   ///< Up, camera frame, unit.
  std::optional<Eigen::Isometry3d> T_world_camera;      ///< Pose, when known.
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();  ///< Up, world frame (posed only).
  double camera_height_m = 0.0;  ///< Up coordinate of the camera centre (0 when unposed).
  /// Up coordinate of a camera-frame point, metres. Planes are measured at their centroid: at
  /// the foot of the perpendicular from the camera, a far piece tilted by a few degrees (depth
  /// distortion) would be decimetres off its height.
  double HeightOf(const Eigen::Vector3d& point_cam) const;
};
/// The height frame of `ctx`.
HeightFrame MakeHeightFrame(const ValidationContext& ctx);

/// A floor candidate that passed CheckFloorCandidates, with its height.
struct FloorCandidate {
  const Candidate* candidate = nullptr;  ///< Into the caller's candidates.
  double height_m = 0.0;                 ///< HeightFrame::HeightOf its plane's centroid.
};

/// Step 1 (dangling removal, size): the wall and floor candidates of at least min_area_m2; the
/// others are appended to `rejected`.
struct BuildingCandidates {
  std::vector<const Candidate*> floors, walls;  ///< Into `candidates`.
};
BuildingCandidates RemoveDangling(const std::vector<DetectedPlane>& planes,
                                  const std::vector<Candidate>& candidates,
                                  const ValidationConfig& config,
                                  std::vector<RejectedPlane>* rejected);

/// Step 2: floors horizontal, facing up and below the camera. Below the camera means at least
/// min_floor_below_camera_m (the camera height prior) unless the plane lies within
/// step_height_m of `tracked_floor_m` (the camera may go low once the floor is known).
std::vector<FloorCandidate> CheckFloorCandidates(const std::vector<DetectedPlane>& planes,
                                                 const std::vector<const Candidate*>& floors,
                                                 const HeightFrame& hf,
                                                 std::optional<double> tracked_floor_m,
                                                 const ValidationConfig& config,
                                                 std::vector<RejectedPlane>* rejected);

/// Step 3: the floor height: camera_height_m below the camera when configured, else
/// `tracked_floor_m`, else the lowest candidate with at least frame_floor_min_share of the
/// best-supported candidate's inliers (a small low outlier does not beat the real floor).
std::optional<double> ChooseFloorReference(const std::vector<DetectedPlane>& planes,
                                           const std::vector<FloorCandidate>& floors,
                                           const HeightFrame& hf,
                                           std::optional<double> tracked_floor_m,
                                           const ValidationConfig& config);

/// Dangling removal + structural validation. Stateless; the caller keeps a FloorTracker.
class StructuralValidator {
 public:
  /// Validates `config` and `sensor` (std::invalid_argument).
  explicit StructuralValidator(const ValidationConfig& config, const SensorConfig& sensor = {});
  /// Validates labelled candidates of `planes` (indices must be valid). Components get world
  /// planes when ctx.T_world_camera is set.
  ValidationResult Validate(const std::vector<DetectedPlane>& planes,
                            const std::vector<Candidate>& candidates,
                            const ValidationContext& ctx) const;
  const ValidationConfig& config() const { return config_; }

 private:
  ValidationConfig config_;
  SensorConfig sensor_;
};

/// A validated component of `planes[c.plane_index]` with label `c.label` (world plane when
/// `T_world_camera` is given).
Component MakeComponent(const std::vector<DetectedPlane>& planes, const Candidate& c,
                        const std::optional<Eigen::Isometry3d>& T_world_camera);

}  // namespace strux::components
