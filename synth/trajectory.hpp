#pragma once
/// \file trajectory.hpp
/// Hand-held-like camera trajectories through the free space of a scene, and a drifting
/// odometry derived from them.
///
/// Path: waypoints (the description's, else a tour of the rooms through their doors with
/// random free points per room), a centripetal Catmull-Rom spline through them, resampled at a
/// slowly varying walking speed. View: the walking direction plus a slow yaw sweep, turned
/// away from walls closer than 1.8 m so that the camera looks at walls across the room, a
/// slightly downward pitch, and a small high-frequency shake. Every pose keeps `clearance_m`
/// from walls and furniture (checked; otherwise another random tour is tried). Optionally
/// (max_roll_deg, max_pitch_deg > 0) a strongly tilted hand-held camera: roll and pitch sweep
/// smoothly over [-max, max].

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "synth/scene.hpp"

namespace strux::synth {

/// Trajectory generator settings.
struct TrajectoryConfig {
  int frames = 300;              ///< Number of poses.
  double rate_hz = 30.0;         ///< Frame rate, Hz.
  double start_time_s = 1000.0;  ///< Timestamp of the first pose, seconds.
  double speed_mps = 0.45;       ///< Mean walking speed, metres per second.
  double height_min_m = 1.2;     ///< Lowest camera height, metres.
  double height_max_m = 1.6;     ///< Highest camera height, metres.
  double clearance_m = 0.3;      ///< Minimum distance to walls and furniture, metres.
  double yaw_sweep_deg = 35.0;   ///< Amplitude of the slow look-around, degrees.
  double pitch_deg = -12.0;      ///< Mean pitch (negative looks down), degrees.
  double shake_rot_deg = 0.25;   ///< Amplitude of the high-frequency rotational shake, degrees.
  double shake_trans_m = 0.002;  ///< Amplitude of the high-frequency translational shake, m.
  int max_attempts = 40;         ///< Random tours tried before giving up.
  double max_roll_deg = 0.0;  ///< > 0: roll about the optical axis sweeps smoothly over [-max, max]
                              ///< degrees (0..90; replaces the default 1.5 degree wobble; the
                              ///< shake stays inside the bound). 0 = off.
  double max_pitch_deg = 0.0;  ///< > 0: pitch sweeps smoothly over [-max, max] degrees (0..80;
                               ///< replaces pitch_deg and its 6 degree wobble). 0 = off.
  int laps = 0;  ///< > 0: the walk is exactly `laps` rounds of the route and ends where it
                 ///< started (waypoints: the closed loop, or out and back for an open path;
                 ///< else `laps` random door tours and a return to the first point); the mean
                 ///< speed is then set so that the walk takes `frames` frames (speed_mps is
                 ///< ignored; see RouteLengthM). 0 = repeat the route until the frames run out.

  /// Throws std::invalid_argument for non-positive counts/rates, inconsistent heights, tilt
  /// maxima outside [0, 90] (roll) / [0, 80] (pitch) degrees or laps outside [0, 100].
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("frames", self.frames);
    v("rate_hz", self.rate_hz);
    v("start_time_s", self.start_time_s);
    v("speed_mps", self.speed_mps);
    v("height_min_m", self.height_min_m);
    v("height_max_m", self.height_max_m);
    v("clearance_m", self.clearance_m);
    v("yaw_sweep_deg", self.yaw_sweep_deg);
    v("pitch_deg", self.pitch_deg);
    v("shake_rot_deg", self.shake_rot_deg);
    v("shake_trans_m", self.shake_trans_m);
    v("max_attempts", self.max_attempts);
    v("max_roll_deg", self.max_roll_deg);
    v("max_pitch_deg", self.max_pitch_deg);
    v("laps", self.laps);
  }
};

/// Timestamped camera-to-world poses.
struct Trajectory {
  std::vector<double> timestamps_s;               ///< Seconds.
  std::vector<Eigen::Isometry3d> T_world_camera;  ///< Camera-to-world, metres.
};

/// Generates a trajectory of config.frames poses in `scene`, deterministic for `seed`.
/// Throws std::runtime_error naming the scene when no collision-free path is found (e.g. rooms
/// too small for the clearance, or rooms not connected by doors).
Trajectory GenerateTrajectory(const SceneModel& scene, const TrajectoryConfig& config,
                              uint64_t seed);

/// Length in metres of the horizontal path of `traj` (sum of the camera steps in x, y): with
/// TrajectoryConfig::laps the mean speed is this length over the duration.
double RouteLengthM(const Trajectory& traj);

/// Odometry drift model: each relative motion is perturbed in proportion to its length, plus a
/// constant scale error; errors accumulate (random walk in the relative motion).
struct OdometryConfig {
  double trans_sigma_per_m = 0.02;     ///< Translation noise per axis, metres per metre moved.
  double rot_sigma_deg_per_m = 0.8;    ///< Rotation noise per axis, degrees per metre moved.
  double rot_sigma_deg_per_rad = 1.5;  ///< Rotation noise per axis, degrees per radian turned.
  double scale_sigma = 0.01;           ///< Sigma of the constant scale error (1 + e).

  /// Throws std::invalid_argument for negative sigmas.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("trans_sigma_per_m", self.trans_sigma_per_m);
    v("rot_sigma_deg_per_m", self.rot_sigma_deg_per_m);
    v("rot_sigma_deg_per_rad", self.rot_sigma_deg_per_rad);
    v("scale_sigma", self.scale_sigma);
  }
};

/// Drifting odometry for the ground-truth poses (same first pose), deterministic for `seed`.
std::vector<Eigen::Isometry3d> SimulateOdometry(
    const std::vector<Eigen::Isometry3d>& T_world_camera, const OdometryConfig& config,
    uint64_t seed);

/// Camera-to-world pose at `eye` looking along yaw/pitch (radians; yaw from +x about z, pitch
/// up positive) with roll `roll_rad` about the optical axis; camera x right, y down, z forward.
Eigen::Isometry3d PoseFromYawPitchRoll(const Eigen::Vector3d& eye, double yaw_rad, double pitch_rad,
                                       double roll_rad);

}  // namespace strux::synth
