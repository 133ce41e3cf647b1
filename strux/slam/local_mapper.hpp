#pragma once
/// \file local_mapper.hpp
/// Local mapping (ORB-SLAM's second thread, here single-threaded steps that the runtime runs on
/// its mapping thread): a new keyframe's unmatched keypoints with depth become map points, the
/// keyframe's building components initialise their plane landmarks, a local bundle adjustment
/// refines the window of covisible keyframes (with the building-component constraints), and
/// points that later frames do not confirm are culled.
///
/// The steps are split so that the expensive solve runs without the map's lock:
///   InsertKeyframe (locked) -> BuildLocalProblem (locked) -> SolveBundleAdjustment (unlocked)
///   -> ApplyLocalResult (locked).

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "strux/geometry/sensor.hpp"
#include "strux/slam/keypoint_noise.hpp"
#include "strux/slam/optimizer.hpp"
#include "strux/slam/slam_map.hpp"

namespace strux::slam {

/// Which building-component constraints enter the bundle adjustments (each switchable).
struct ConstraintsConfig {
  bool enabled = true;              ///< Master switch (`strux slam --constraints on|off`).
  bool plane_observations = true;   ///< Keyframe-to-plane residuals.
  bool points_on_planes = true;     ///< Map points on a component lie on its plane.
  bool floor_along_gravity = true;  ///< The floor's normal along up (when up is known).
  bool walls_vertical = true;       ///< Walls' normals perpendicular to up.
  bool manhattan_walls = false;     ///< Walls within manhattan_tolerance_deg of parallel or
                                    ///< perpendicular to each other are made exactly so. Off by
                                    ///< default: without the room layout it ties any two walls
                                    ///< (vS-Graphs ties only the walls of one room), which
                                    ///< costs on real sequences (docs/benchmarks.md, issue 11).
  double manhattan_tolerance_deg = 4.0;  ///< See manhattan_walls, degrees.
  double prior_sigma_deg = 1.0;          ///< Sigma of the structural priors, degrees.
  double point_on_plane_sigma_m = 0.02;  ///< Sigma of point-on-plane residuals, metres.
  double point_on_plane_max_m = 0.05;    ///< A point farther than this from its plane when
                                         ///< created is not tied to it, metres.
  double sigma_normal_min_deg = 1.0;     ///< Floor of a plane observation's normal sigma.
  double sigma_offset_min_m = 0.01;      ///< Floor of a plane observation's offset sigma.
  double offset_sigma_per_m = 0.01;      ///< A plane observation's offset sigma grows by this per
                                         ///< metre of range (calibration error of real depth,
                                         ///< about 1 % of the range), metres per metre.
  double gate_sigmas = 3.0;              ///< A sighting farther than this many sigmas from its
                                         ///< landmark at the keyframe's pose is not used.
  double normal_sigma_lever_m = 0.5;     ///< Its normal sigma is the offset sigma over this lever
                                         ///< (half a component's extent), metres.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("enabled", self.enabled);
    v("plane_observations", self.plane_observations);
    v("points_on_planes", self.points_on_planes);
    v("floor_along_gravity", self.floor_along_gravity);
    v("walls_vertical", self.walls_vertical);
    v("manhattan_walls", self.manhattan_walls);
    v("manhattan_tolerance_deg", self.manhattan_tolerance_deg);
    v("prior_sigma_deg", self.prior_sigma_deg);
    v("point_on_plane_sigma_m", self.point_on_plane_sigma_m);
    v("point_on_plane_max_m", self.point_on_plane_max_m);
    v("sigma_normal_min_deg", self.sigma_normal_min_deg);
    v("sigma_offset_min_m", self.sigma_offset_min_m);
    v("offset_sigma_per_m", self.offset_sigma_per_m);
    v("normal_sigma_lever_m", self.normal_sigma_lever_m);
    v("gate_sigmas", self.gate_sigmas);
  }
};

/// Configuration of local mapping.
struct LocalMappingConfig {
  double max_point_depth_m = 4.0;  ///< Keypoints deeper than this make no new point, metres.
  int window_keyframes = 8;        ///< Keyframes optimised: the new one and its covisible ones.
  int max_fixed_keyframes = 16;    ///< Keyframes that see window points, held fixed.
  int cull_after_keyframes = 3;    ///< Points this many keyframes old ...
  int min_observations = 2;        ///< ... with fewer observing keyframes are culled.
  KeypointNoiseConfig noise;       ///< Keypoint pixel and depth noise.
  BaConfig ba;                     ///< Optimiser settings of the local bundle adjustment.
  ConstraintsConfig constraints;   ///< Building-component constraints.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("max_point_depth_m", self.max_point_depth_m);
    v("window_keyframes", self.window_keyframes);
    v("max_fixed_keyframes", self.max_fixed_keyframes);
    v("cull_after_keyframes", self.cull_after_keyframes);
    v("min_observations", self.min_observations);
    v("noise", self.noise);
    v("ba", self.ba);
    v("constraints", self.constraints);
  }
};

/// What ApplyLocalResult changed.
struct LocalMappingReport {
  int new_points = 0;            ///< Points created by InsertKeyframe.
  int culled_points = 0;         ///< Points culled.
  int outlier_observations = 0;  ///< Observations the bundle adjustment rejected.
  int keyframes_optimised = 0;   ///< Free keyframes of the problem.
  int planes = 0;                ///< Plane landmarks in the problem.
  double solve_ms = 0.0;         ///< Time of SolveBundleAdjustment (filled by the caller).
};

/// Local mapping steps (see the file comment).
class LocalMapper {
 public:
  /// Validates `config` and `sensor` (std::invalid_argument).
  LocalMapper(LocalMappingConfig config, SensorConfig sensor);

  /// Creates the points of keyframe `keyframe_id` (already in `map`, with the tracked points
  /// recorded) and initialises the plane landmarks it sighted. Returns the new point count.
  int InsertKeyframe(SlamMap& map, int keyframe_id) const;

  /// The local bundle adjustment problem around keyframe `keyframe_id`. `up_world`: the unit up
  /// direction in the map's world frame when known (enables the gravity priors).
  BaProblem BuildLocalProblem(const SlamMap& map, int keyframe_id,
                              const std::optional<Eigen::Vector3d>& up_world) const;

  /// The global bundle adjustment problem: every good keyframe (the first fixed), every good
  /// point and every plane landmark with its constraints.
  BaProblem BuildGlobalProblem(const SlamMap& map,
                               const std::optional<Eigen::Vector3d>& up_world) const;

  /// Writes `result` back into `map` (poses, points, planes), removes the rejected
  /// observations and culls unconfirmed points. Returns what changed.
  LocalMappingReport ApplyLocalResult(SlamMap& map, const BaProblem& problem,
                                      const BaResult& result, int keyframe_id) const;

  const LocalMappingConfig& config() const { return config_; }

 private:
  BaProblem BuildProblem(const SlamMap& map, const std::vector<int>& window,
                         const std::optional<Eigen::Vector3d>& up_world) const;
  void AddPlaneTerms(const SlamMap& map, const std::vector<int>& keyframes,
                     const std::optional<Eigen::Vector3d>& up_world, BaProblem* problem) const;
  int CullPoints(SlamMap& map, int keyframe_id) const;

  LocalMappingConfig config_;
  SensorConfig sensor_;
};

/// The structural priors among `planes` (floor along `up_world`, walls vertical, near-parallel
/// or near-perpendicular walls made exact) that `config` enables.
std::vector<BaPlanePrior> StructuralPriors(const std::vector<PlaneLandmark>& planes,
                                           const std::optional<Eigen::Vector3d>& up_world,
                                           const ConstraintsConfig& config);

}  // namespace strux::slam
