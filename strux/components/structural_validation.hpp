#pragma once
/// \file structural_validation.hpp
/// Stage 4 of the paper (post-processing): dangling removal (only walls and floors stay), then
/// structural validation against gravity: floors horizontal and below the camera and not more
/// than a step above the lowest floor; walls vertical and perpendicular to the floor.
/// Also: labels from geometry alone (the `none` ablation), gravity estimation from the planes,
/// and the FloorTracker that remembers the lowest floor of a sequence.

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::components {

/// Configuration of StructuralValidator (and of the geometry-only labelling).
struct ValidationConfig {
  double floor_tol_deg = 10.0;            ///< Floor normal within this angle of up, degrees.
  double wall_tol_deg = 10.0;             ///< Wall normal within this angle of horizontal, degrees.
  double perpendicular_tol_deg = 12.0;    ///< Wall vs this frame's floor: 90 deg within this.
  double step_height_m = 0.25;            ///< A horizontal plane this far above the floor is not
                                          ///< a floor (table, bed, counter), metres.
  double min_floor_below_camera_m = 0.2;  ///< A floor lies at least this far below the camera.
  double camera_height_m = 0.0;           ///< Known camera height above the floor, metres (0: use
                                          ///< the lowest floor seen instead).
  double min_area_m2 = 0.0;               ///< Smallest plane extent (major x minor side) of a
                                          ///< component, m^2 (0 = any size).
  bool merge_coplanar_floors = true;      ///< Floor pieces of one plane (split by furniture)
                                          ///< become one component.
  bool merge_coplanar_walls = false;      ///< Same for walls (off: a door splits wall components).
  double merge_angle_deg = 4.0;           ///< Coplanar: normals within this angle, degrees.
  double merge_offset_m = 0.05;           ///< Coplanar: offsets within this distance, metres.
  double geometry_label_tol_deg = 30.0;   ///< `none`: planes within this of horizontal/vertical
                                          ///< become floor/wall candidates (then validated).
  double gravity_prior_tol_deg = 45.0;    ///< Gravity estimation: planes within this of the prior
                                          ///< (camera y axis down) may define up, degrees.

  void Validate() const {
    for (double a : {floor_tol_deg, wall_tol_deg, perpendicular_tol_deg, geometry_label_tol_deg,
                     gravity_prior_tol_deg}) {
      if (!(a > 0.0 && a < 90.0))
        throw std::invalid_argument("ValidationConfig: angle tolerances must be in (0, 90) deg");
    }
    if (!(step_height_m > 0.0 && min_floor_below_camera_m >= 0.0 && camera_height_m >= 0.0))
      throw std::invalid_argument("ValidationConfig: heights must be >= 0 (step > 0)");
    if (!(merge_angle_deg > 0.0 && merge_offset_m > 0.0))
      throw std::invalid_argument("ValidationConfig: merge tolerances must be > 0");
    if (!(min_area_m2 >= 0.0))
      throw std::invalid_argument("ValidationConfig.min_area_m2: must be >= 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("floor_tol_deg", self.floor_tol_deg);
    v("wall_tol_deg", self.wall_tol_deg);
    v("perpendicular_tol_deg", self.perpendicular_tol_deg);
    v("step_height_m", self.step_height_m);
    v("min_floor_below_camera_m", self.min_floor_below_camera_m);
    v("camera_height_m", self.camera_height_m);
    v("min_area_m2", self.min_area_m2);
    v("merge_coplanar_floors", self.merge_coplanar_floors);
    v("merge_coplanar_walls", self.merge_coplanar_walls);
    v("merge_angle_deg", self.merge_angle_deg);
    v("merge_offset_m", self.merge_offset_m);
    v("geometry_label_tol_deg", self.geometry_label_tol_deg);
    v("gravity_prior_tol_deg", self.gravity_prior_tol_deg);
  }
};

/// Where the up direction of a frame came from.
enum class UpSource { kGiven, kFloor, kWalls, kPrior };

/// Up (= -gravity) in the camera frame.
struct UpEstimate {
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();  ///< Unit vector, camera frame.
  UpSource source = UpSource::kPrior;                  ///< How it was found.
};

/// Estimates up in the camera frame from labelled candidates: the normal of the largest floor
/// within `gravity_prior_tol_deg` of the prior (camera -y), else the common perpendicular of two
/// walls, else the prior projected onto the one wall, else the prior itself.
UpEstimate EstimateUp(const std::vector<DetectedPlane>& planes,
                      const std::vector<Candidate>& candidates, const ValidationConfig& config);

/// Labels from geometry alone (the `none` ablation): normals within `tol_deg` of `up_cam` ->
/// floor, of -up -> ceiling, of horizontal -> wall; the rest are rejected as kOblique.
struct GeometryLabels {
  std::vector<Candidate> candidates;    ///< Labelled planes (score = 1 - angle / tol).
  std::vector<RejectedPlane> rejected;  ///< Oblique planes.
};
/// See GeometryLabels. `up_cam` is a unit vector in the camera frame.
GeometryLabels LabelFromGeometry(const std::vector<DetectedPlane>& planes,
                                 const Eigen::Vector3d& up_cam, double tol_deg);

/// Per-frame inputs of the validator besides the planes.
struct ValidationContext {
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();  ///< Up in the camera frame, unit.
  std::optional<Eigen::Isometry3d> T_world_camera;     ///< Pose, when known.
  std::optional<Eigen::Vector3d> up_world;  ///< Up in the world frame (needed for heights in the
                                            ///< world; with a pose but none: R * up_cam).
  std::optional<double> lowest_floor_height_m;  ///< From FloorTracker: lowest floor height so
                                                ///< far (world up coordinate), when posed.
};

/// Output of StructuralValidator::Validate.
struct ValidationResult {
  std::vector<Component> components;     ///< Walls and floors that passed.
  std::vector<RejectedPlane> rejected;   ///< Everything else, with reasons.
  std::optional<double> floor_height_m;  ///< Floor reference used (world up coordinate when
                                         ///< posed, else relative to the camera centre).
  std::vector<double> floor_heights_m;   ///< Heights of the accepted floors (same frame).
};

/// Dangling removal + structural validation. Stateless; the caller keeps a FloorTracker.
class StructuralValidator {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit StructuralValidator(const ValidationConfig& config);
  /// Validates labelled candidates of `planes` (indices must be valid). Components get world
  /// planes when ctx.T_world_camera is set.
  ValidationResult Validate(const std::vector<DetectedPlane>& planes,
                            const std::vector<Candidate>& candidates,
                            const ValidationContext& ctx) const;
  const ValidationConfig& config() const { return config_; }

 private:
  ValidationConfig config_;
};

/// The lowest floor height seen so far in a sequence (world up coordinate, metres).
class FloorTracker {
 public:
  /// Folds in the floors accepted in one frame (ValidationResult::floor_heights_m of a posed
  /// frame).
  void Update(const std::vector<double>& floor_heights_m);
  /// Lowest floor so far; std::nullopt before the first floor.
  std::optional<double> lowest() const { return lowest_; }
  /// Forgets the sequence.
  void Reset() { lowest_.reset(); }

 private:
  std::optional<double> lowest_;
};

}  // namespace strux::components

namespace strux {
template <>
struct EnumNames<components::UpSource> {
  using U = components::UpSource;
  static constexpr std::array<std::pair<U, const char*>, 4> kTable{
      {{U::kGiven, "given"}, {U::kFloor, "floor"}, {U::kWalls, "walls"}, {U::kPrior, "prior"}}};
};
}  // namespace strux
