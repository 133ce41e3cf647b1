#pragma once
/// \file optimizer.hpp
/// The one bundle-adjustment entry point of the SLAM: motion-only tracking refinement (one free
/// pose, fixed points), local BA over a keyframe window, global BA after a loop, and pose-graph
/// optimisation (relative-pose edges only) all build a BaProblem and call SolveBundleAdjustment.
///
/// Frames and units: poses are T_camera_world (world -> camera), points and room centres are
/// world-frame metres, planes are canonical plane_world (n . p + d = 0, |n| = 1, d in metres;
/// strux/geometry/plane.hpp), plane observations are canonical camera-frame planes. Ids are the
/// caller's (any ints, unique per kind); observations refer to them. Residuals are the factors
/// of factors.hpp on the manifolds of manifolds.hpp.
///
/// Robust estimation (as ORB-SLAM): the point observations carry a Huber kernel; after each of
/// `robust_passes` optimisations every point observation is classified by its chi-square (the
/// whitened squared residual) against the 95% threshold of its degrees of freedom (3 with depth,
/// 2 without); the next pass optimises with the inliers only (an observation rejected earlier
/// comes back when it fits again). The final classification is BaResult::observation_inlier.
/// Passes stop early when a converged pass leaves the classification unchanged.
///
/// Plane noise (BaConfig::plane_noise_from_residuals): real plane observations carry biases of
/// their depth (range-dependent, centimetres at a few metres) that no sensor sigma describes.
/// After each pass every plane landmark's observations, and separately its points on it, get a
/// variance factor chi2 / redundancy (Foerstner's variance-component estimation; a point-on-
/// plane residual's redundancy is the share its point's own observations do not absorb),
/// relative to the point observations' factor; a factor above 1 inflates that group's sigmas by
/// its square root for the next pass (its points on the plane at least as much as its
/// observations). Landmarks that agree with the points keep their weight, biased ones lose it.
/// The passes go on (up to plane_noise_passes) while an inflation changes by more than 5 %.
///
/// Solvers: Ceres Levenberg-Marquardt with SPARSE_SCHUR or DENSE_SCHUR (points eliminated first)
/// when both points and other blocks are free, DENSE_QR for small problems without free points,
/// SPARSE_NORMAL_CHOLESKY for large ones (pose graphs). A problem whose only free block is one
/// pose (motion-only tracking) goes to a dedicated 6x6 Levenberg-Marquardt on the same residuals
/// (BaConfig::fast_single_pose), which gives the same result without Ceres' per-solve overhead.
/// Fixed points are folded into their observations' residuals.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::slam {

/// A camera pose to optimise.
struct BaPose {
  int id = 0;                                                        ///< Caller's pose id.
  Eigen::Isometry3d T_camera_world = Eigen::Isometry3d::Identity();  ///< World -> camera.
  bool fixed = false;                                                ///< Held constant (gauge).
};

/// A map point.
struct BaPoint {
  int id = 0;                                         ///< Caller's point id.
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< Position, world frame, metres.
  bool fixed = false;                                 ///< Held constant (motion-only BA).
};

/// One keypoint observation of a point in a pose's image (RgbdPointFactor).
struct BaPointObservation {
  int pose_id = 0;                               ///< Observing pose (BaPose::id).
  int point_id = 0;                              ///< Observed point (BaPoint::id).
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< Keypoint, pixels (undistorted).
  double depth_m = 0.0;         ///< Measured depth along the optical axis, metres; <= 0: none.
  double sigma_px = 1.0;        ///< Keypoint noise, pixels (> 0; scale it with the octave).
  double sigma_depth_m = 0.01;  ///< Depth noise, metres (> 0 when depth_m > 0).
};

/// A plane landmark (wall, floor, ...).
struct BaPlane {
  int id = 0;          ///< Caller's plane id.
  Plane plane_world;   ///< Canonical plane, world frame (unit normal, d in metres).
  bool fixed = false;  ///< Held constant.
};

/// A plane detected in one pose's image (PlaneObservationFactor).
struct BaPlaneObservation {
  int pose_id = 0;                 ///< Observing pose (BaPose::id).
  int plane_id = 0;                ///< Observed plane (BaPlane::id).
  Plane plane_cam;                 ///< Detected canonical plane, camera frame.
  double sigma_normal_rad = 0.02;  ///< Normal noise, radians (> 0).
  double sigma_offset_m = 0.02;    ///< Offset noise, metres (> 0).
};

/// A point lying on a plane (PointOnPlaneFactor).
struct BaPointOnPlane {
  int point_id = 0;       ///< The point (BaPoint::id).
  int plane_id = 0;       ///< The plane (BaPlane::id).
  double sigma_m = 0.02;  ///< Point-to-plane distance noise, metres (> 0).
};

/// A structural prior on one plane or between two planes.
struct BaPlanePrior {
  enum class Kind {
    kNormalAlong,       ///< n_a along direction_world (the floor normal along up).
    kHorizontalNormal,  ///< n_a orthogonal to direction_world (= up; a wall).
    kPerpendicular,     ///< n_a orthogonal to n_b.
    kParallel,          ///< n_a = n_b.
    kOpposite,          ///< n_a = -n_b (two facing walls, normals into the room).
  };
  Kind kind = Kind::kNormalAlong;  ///< Which prior.
  int plane_a = 0;                 ///< First plane (BaPlane::id).
  int plane_b = -1;                ///< Second plane for the pairwise kinds, else unused (-1).
  Eigen::Vector3d direction_world = Eigen::Vector3d::UnitZ();  ///< Direction (unit or not,
                                                               ///< non-zero) for the unary kinds.
  double sigma_rad = 0.01;                                     ///< Angle noise, radians (> 0).
};

/// A room node: a centre tied to pairs of facing walls (RoomCentreFactor per pair).
struct BaRoom {
  int id = 0;                                              ///< Caller's room id.
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();  ///< Centre, world, metres (free).
  std::vector<std::pair<int, int>> facing_walls;           ///< Pairs of facing walls (BaPlane::id),
                                                           ///< normals pointing into the room.
  double sigma_m = 0.05;  ///< Noise of the distance difference, metres (> 0).
};

/// A pose-graph edge (RelativePoseFactor).
struct BaRelativePose {
  int pose_a = 0;                                           ///< First pose (BaPose::id).
  int pose_b = 0;                                           ///< Second pose (BaPose::id).
  Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();  ///< Pose b in a's camera frame
                                                            ///< (T_a_cw * T_b_cw^-1).
  Eigen::Matrix<double, 6, 6> sqrt_information =
      Eigen::Matrix<double, 6, 6>::Identity();  ///< Square-root information of [t (m); rot
                                                ///< (rad)], units 1/m and 1/rad.
};

/// Everything one optimisation sees.
struct BaProblem {
  PinholeCamera camera;                          ///< Intrinsics of every pose's image.
  std::vector<BaPose> poses;                     ///< Poses (ids unique).
  std::vector<BaPoint> points;                   ///< Points (ids unique; repeated ids allowed only
                                                 ///< with identical p_world and fixed).
  std::vector<BaPointObservation> observations;  ///< Keypoint observations.
  std::vector<BaPlane> planes;                   ///< Plane landmarks (ids unique).
  std::vector<BaPlaneObservation> plane_observations;  ///< Plane detections.
  std::vector<BaPointOnPlane> points_on_planes;        ///< Point-plane memberships.
  std::vector<BaPlanePrior> priors;                    ///< Structural priors.
  std::vector<BaRoom> rooms;                           ///< Room nodes (ids unique).
  std::vector<BaRelativePose> relative_poses;          ///< Pose-graph edges.

  /// Throws std::invalid_argument naming the first bad field (unknown or repeated id,
  /// non-positive sigma, zero normal or direction, invalid camera).
  void Validate() const;
};

/// Optimiser settings.
struct BaConfig {
  int max_iterations = 10;  ///< Levenberg-Marquardt iterations per robust pass (> 0).
  int robust_passes = 2;    ///< Optimise / reject-outliers passes (>= 1), see the file comment.
  double huber_delta_rgbd = 2.7955;   ///< Huber threshold of a point observation with depth,
                                      ///< whitened units (sqrt of chi2_rgbd).
  double huber_delta_mono = 2.4477;   ///< Huber threshold without depth (sqrt of chi2_mono).
  double chi2_rgbd = 7.815;           ///< Outlier threshold with depth: chi-square 95%, 3 dof.
  double chi2_mono = 5.991;           ///< Outlier threshold without depth: chi-square 95%, 2 dof.
  double huber_delta_plane = 2.7955;  ///< Huber threshold of a plane observation (3 dof),
                                      ///< whitened units; <= 0 disables the kernel.
  double huber_delta_point_on_plane = 1.96;  ///< Huber threshold of a point-on-plane residual
                                             ///< (1 dof), whitened units; <= 0 disables it.
  double max_solver_time_s = 0.5;      ///< Wall-time limit per robust pass, seconds (> 0); the
                                       ///< synchronous SlamRuntime lifts it (repeatable runs).
  int num_threads = 1;                 ///< Threads Ceres may use for evaluation (>= 1).
  bool use_plane_observations = true;  ///< Add the plane observations.
  bool use_points_on_planes = true;    ///< Add the point-on-plane residuals.
  bool use_priors = true;              ///< Add the structural priors.
  bool use_rooms = true;               ///< Add the room-centre residuals.
  /// Estimate a noise inflation per plane landmark from its residuals after each pass
  /// (variance-component estimation, see the file comment). Off by default: its extra passes
  /// double the local BA's time, which costs more than it gains with threaded mapping on the
  /// real kitchen (docs/benchmarks.md, issue 11).
  bool plane_noise_from_residuals = false;
  /// Passes allowed when plane terms exist (the larger of this and robust_passes; they stop
  /// when the inflations and the inliers settle).
  int plane_noise_passes = 5;
  /// A group with less redundancy (expected chi2) keeps its sigmas (> 0).
  double plane_noise_min_dof = 3.0;
  /// When the only free block is one pose (motion-only), solve with a dedicated 6x6
  /// Levenberg-Marquardt on the same residuals and kernels instead of Ceres (several times
  /// faster; max_solver_time_s and num_threads are then unused).
  bool fast_single_pose = true;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("max_iterations", self.max_iterations);
    v("robust_passes", self.robust_passes);
    v("huber_delta_rgbd", self.huber_delta_rgbd);
    v("huber_delta_mono", self.huber_delta_mono);
    v("chi2_rgbd", self.chi2_rgbd);
    v("chi2_mono", self.chi2_mono);
    v("huber_delta_plane", self.huber_delta_plane);
    v("huber_delta_point_on_plane", self.huber_delta_point_on_plane);
    v("max_solver_time_s", self.max_solver_time_s);
    v("num_threads", self.num_threads);
    v("use_plane_observations", self.use_plane_observations);
    v("use_points_on_planes", self.use_points_on_planes);
    v("use_priors", self.use_priors);
    v("use_rooms", self.use_rooms);
    v("plane_noise_from_residuals", self.plane_noise_from_residuals);
    v("plane_noise_passes", self.plane_noise_passes);
    v("plane_noise_min_dof", self.plane_noise_min_dof);
    v("fast_single_pose", self.fast_single_pose);
  }
};

/// The optimised state, in the order and with the ids of the problem.
struct BaResult {
  std::vector<BaPose> poses;             ///< All poses (fixed and unconstrained ones unchanged).
  std::vector<BaPoint> points;           ///< All points.
  std::vector<BaPlane> planes;           ///< All planes.
  std::vector<BaRoom> rooms;             ///< All rooms with optimised centres.
  std::vector<bool> observation_inlier;  ///< Per BaProblem::observations: chi-square below
                                         ///< its threshold at the end.
  std::vector<double> plane_observation_inflation;  ///< Per BaProblem::planes: sigma multiplier
                                                    ///< of its observations estimated after the
                                                    ///< last pass (1 when none or off).
  std::vector<double> point_on_plane_inflation;     ///< Per BaProblem::planes: the same for its
                                                    ///< points on it (1 when none or off).
  double initial_cost = 0.0;  ///< Ceres cost (1/2 sum of robustified squares) before pass 1.
  double final_cost = 0.0;    ///< Ceres cost after the last pass (its inlier set).
  int iterations = 0;         ///< Levenberg-Marquardt iterations over all passes.
  bool converged = false;     ///< The last pass ended by a convergence criterion.
};

/// Optimises `problem` (see the file comment). Throws std::invalid_argument when the problem or
/// config is invalid. Deterministic for num_threads = 1; no I/O (Ceres logging silenced).
BaResult SolveBundleAdjustment(const BaProblem& problem, const BaConfig& config);

}  // namespace strux::slam
