#pragma once
/// \file trajectory_eval.hpp
/// `strux eval ate`: the trajectory error of an estimated camera trajectory against ground truth,
/// as the TUM RGB-D benchmark's evaluate_ate.py / evaluate_rpe.py define it.
///
/// Both trajectories are camera-to-world (T_world_camera, metres, seconds), each in its own world
/// frame. The estimate is associated with the ground truth by timestamp (associate.py), aligned
/// to it by Horn's closed form (rotation + translation; optionally a scale: Umeyama's sim(3)),
/// and then:
///  - ATE: the translational residuals |p_gt - align(p_est)| of the associated pairs (m);
///  - RPE over delta seconds (1 s): E_i = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) for the associated pairs
///    i, j whose ground-truth stamps are delta apart (Q: ground truth, P: aligned estimate);
///  - the tracked share: associated ground-truth poses / all ground-truth poses (the bracketed
///    figure of the paper's Table II).

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "io/trajectory.hpp"

namespace strux::eval {

/// Options of the trajectory evaluation.
struct TrajectoryEvalConfig {
  double max_time_diff_s = 0.02;  ///< A pair's stamps differ by less than this, seconds.
  bool with_scale = false;        ///< Also estimate a scale (sim(3)); else SE(3).
  double rpe_delta_s = 1.0;       ///< RPE step on the ground-truth stamps, seconds.

  /// Throws std::invalid_argument naming the field when max_time_diff_s or rpe_delta_s is not a
  /// positive finite number.
  void Validate() const;
};

/// One associated pair: indices into the ground-truth and the estimated samples.
struct TimePair {
  size_t gt = 0;   ///< Index into the ground truth's samples.
  size_t est = 0;  ///< Index into the estimate's samples.
};

/// The similarity that maps estimated positions into the ground-truth world frame:
/// p_gt = scale * R * p_est + t, with R and t held in T_gtworld_estworld.
struct TrajectoryAlignment {
  Eigen::Isometry3d T_gtworld_estworld = Eigen::Isometry3d::Identity();  ///< R, t (metres).
  double scale = 1.0;                                                    ///< 1 for SE(3) alignment.

  /// An estimated position (est world, m) in the ground-truth world frame.
  Eigen::Vector3d Apply(const Eigen::Vector3d& p_estworld) const;
  /// An estimated camera pose (T_estworld_camera) as T_gtworld_camera: rotated, its
  /// translation mapped by Apply.
  Eigen::Isometry3d Apply(const Eigen::Isometry3d& T_estworld_camera) const;
};

/// Summary of a list of non-negative errors (numpy's definitions: the median of an even count
/// is the mean of the middle two, std is the population standard deviation). All zero when
/// `count` is 0.
struct ErrorStats {
  size_t count = 0;
  double rmse = 0.0, mean = 0.0, median = 0.0, std = 0.0, min = 0.0, max = 0.0;
};

/// Relative pose error over rpe_delta_s.
struct RpeResult {
  double delta_s = 1.0;  ///< Step between the two poses of a pair, seconds.
  ErrorStats trans_m;    ///< |translation of E_i|, metres per delta_s.
  ErrorStats rot_deg;    ///< Rotation angle of E_i, degrees per delta_s.
};

/// Everything `strux eval ate` reports.
struct TrajectoryMetrics {
  std::string gt_path, est_path;       ///< Where the trajectories came from.
  size_t gt_poses = 0, est_poses = 0;  ///< Samples in each.
  double gt_t0 = 0.0, gt_t1 = 0.0;     ///< Ground-truth time range, seconds.
  double est_t0 = 0.0, est_t1 = 0.0;   ///< Estimate time range, seconds.
  TrajectoryEvalConfig config;         ///< The options used.
  std::vector<TimePair> pairs;         ///< Associated pairs, by ground-truth time.
  double tracked_share = 0.0;          ///< pairs / gt_poses, in [0, 1].
  TrajectoryAlignment alignment;       ///< Estimate -> ground-truth world.
  std::vector<double> ate_errors_m;    ///< Per pair (same order), metres.
  ErrorStats ate_m;                    ///< Summary of ate_errors_m.
  RpeResult rpe;                       ///< RPE over config.rpe_delta_s.
};

/// Associates the samples of `est` with those of `gt` as the TUM benchmark's associate.py does:
/// every (gt, est) with |t_gt - t_est| < max_time_diff_s (s) is a candidate; candidates are taken
/// by increasing |dt| (ties: earlier gt, then earlier est), each sample used at most once.
/// Both trajectories must be sorted by time. Returns the pairs sorted by ground-truth time.
std::vector<TimePair> AssociateByTime(const io::Trajectory& gt, const io::Trajectory& est,
                                      double max_time_diff_s);

/// Horn / Umeyama closed-form alignment: the rotation R, translation t (and, with `with_scale`,
/// scale s) minimising sum_i |p_gt[i] - (s R p_est[i] + t)|^2. Positions in metres, each in its
/// own world frame. Throws std::invalid_argument for different sizes, fewer than 3 points, or
/// (with scale) estimated points that all coincide.
TrajectoryAlignment AlignUmeyama(const std::vector<Eigen::Vector3d>& p_gt,
                                 const std::vector<Eigen::Vector3d>& p_est, bool with_scale);

/// numpy-style summary of `errors` (see ErrorStats).
ErrorStats ComputeErrorStats(std::vector<double> errors);

/// ATE residuals: |p_gt[i] - alignment.Apply(p_est[i])| per pair, metres.
std::vector<double> ComputeAte(const std::vector<Eigen::Vector3d>& p_gt,
                               const std::vector<Eigen::Vector3d>& p_est,
                               const TrajectoryAlignment& alignment);

/// RPE over `delta_s` on the associated pairs, given by ascending ground-truth stamp `t_gt` (s)
/// with ground-truth poses Q = T_world_gt and aligned estimated poses P = T_world_est. For each
/// i, j is the pair whose stamp is closest to t_gt[i] + delta_s; it counts when j > i and the
/// stamp is within `tolerance_s` of that. E_i = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j); translation in
/// metres, angle in degrees. Throws std::invalid_argument for vectors of different sizes.
RpeResult ComputeRpe(const std::vector<double>& t_gt,
                     const std::vector<Eigen::Isometry3d>& T_world_gt,
                     const std::vector<Eigen::Isometry3d>& T_world_est, double delta_s,
                     double tolerance_s);

/// Reads a ground truth: a TUM trajectory file, a folder with groundtruth.txt (TUM layout), or
/// a 7-Scenes folder of frame-NNNNNN.pose.txt files (io/seven_scenes_poses.hpp). Throws
/// io::InputError naming the file (and line) that is bad.
io::Trajectory ReadGroundTruthTrajectory(const std::string& path);

/// Reads an estimated trajectory: a TUM file, or a `strux slam --out` folder (its
/// trajectory.txt). Throws io::InputError naming the file and line of a bad line.
io::Trajectory ReadEstimatedTrajectory(const std::string& path);

/// The evaluation driver: checks both trajectories (io::InputError naming the file and line of
/// a non-finite pose or a repeated timestamp, or an empty trajectory), associates, aligns and
/// computes ATE, RPE and the tracked share. Throws io::InputError when no pairs associate
/// (naming each side's stamp count and time range) or fewer than 3 do, and
/// std::invalid_argument for a bad config.
TrajectoryMetrics EvaluateTrajectory(const io::Trajectory& gt, const io::Trajectory& est,
                                     const TrajectoryEvalConfig& config);

/// A readable table of `m` (lengths in metres, angles in degrees, tracked share in %).
std::string FormatTrajectoryTable(const TrajectoryMetrics& m);

/// `m` as JSON text (keys in docs/formats.md, "strux eval ate").
std::string TrajectoryMetricsJson(const TrajectoryMetrics& m);

}  // namespace strux::eval
