#pragma once
/// \file pose_drift.hpp
/// Slowly drifting copies of the ground-truth poses: the poses a pipeline would get from a
/// drifting SLAM or odometry front end, while the evaluation keeps the exact ones. `strux synth`
/// writes them to DIR/drifted/groundtruth.txt (synth/sequence.hpp).
///
/// Unlike SimulateOdometry (synth/trajectory.hpp: noise on every relative motion, whose rotation
/// errors also bend the path), the drift here is parametrised directly by how fast the pose
/// error grows per metre walked, so that its size is known: the world-frame translation error
/// and the rotation error (a yaw about world z times a tilt about a horizontal world axis) start
/// at zero and grow by at most the configured rate per metre of camera path, along directions
/// that wander slowly (random walks).

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace strux::synth {

/// Pose drift rates (all 0 = off).
struct PoseDriftConfig {
  double trans_cm_per_m = 0.0;     ///< Translation drift, centimetres per metre walked.
  double yaw_deg_per_m = 0.0;      ///< Yaw drift about world z, degrees per metre walked.
  double tilt_deg_per_m = 0.0;     ///< Tilt drift about a horizontal world axis, degrees per metre.
  double wander_per_sqrt_m = 0.3;  ///< Sigma of the random walk of the drift directions,
                                   ///< radians per sqrt(metre walked).

  /// True when any rate is > 0.
  bool Enabled() const { return trans_cm_per_m > 0 || yaw_deg_per_m > 0 || tilt_deg_per_m > 0; }
  /// Throws std::invalid_argument for negative or non-finite values.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("trans_cm_per_m", self.trans_cm_per_m);
    v("yaw_deg_per_m", self.yaw_deg_per_m);
    v("tilt_deg_per_m", self.tilt_deg_per_m);
    v("wander_per_sqrt_m", self.wander_per_sqrt_m);
  }
};

/// Drifted poses and the drift applied to each.
struct DriftedPoses {
  std::vector<Eigen::Isometry3d> T_world_camera;  ///< Drifted camera-to-world poses, metres.
  std::vector<double> walked_m;                   ///< Camera path length up to each pose, metres.
  std::vector<Eigen::Vector3d> trans_error_m;     ///< Drifted minus true position, world, metres.
  std::vector<double> yaw_error_rad;              ///< Yaw part of the rotation error, radians.
  std::vector<double> tilt_error_rad;             ///< Tilt part of the rotation error, radians.
};

/// Drifted copies of the camera-to-world poses `T_world_camera` (metres), deterministic for
/// `seed`. Pose i becomes translation t_i + e_i and rotation Rz(yaw_i) Rtilt_i R_i (the rotation
/// error acts about the camera's own position, so it adds no translation error), where e, yaw
/// and the tilt vector start at zero at the first pose and, per metre walked, change by
/// trans_cm_per_m / 100 metres along a unit 3D direction, by yaw_deg_per_m times the cosine of a
/// wandering angle, and by tilt_deg_per_m along a wandering horizontal direction. Hence
/// |e_i| <= trans rate x walked_i, |yaw_i| <= yaw rate x walked_i and tilt_i <= tilt rate x
/// walked_i. With every rate 0 the poses are returned unchanged. Throws std::invalid_argument
/// for a bad config.
DriftedPoses ApplyPoseDrift(const std::vector<Eigen::Isometry3d>& T_world_camera,
                            const PoseDriftConfig& config, uint64_t seed);

}  // namespace strux::synth
