#include "eval/trajectory_eval.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>
#include <tuple>

#include "io/errors.hpp"
#include "io/seven_scenes_poses.hpp"

namespace strux::eval {
namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / M_PI;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

Eigen::Isometry3d PoseOf(const io::StampedPose& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.q_world_camera.normalized().toRotationMatrix();
  T.translation() = s.t_world_camera;
  return T;
}

/// "line N: " for a TUM sample, "" for samples without a line (7-Scenes).
std::string Where(const io::StampedPose& s) {
  return s.line > 0 ? "line " + std::to_string(s.line) + ": " : "";
}

/// Throws io::InputError naming the file (and line) of an empty trajectory, a non-finite pose
/// or a timestamp that repeats.
void CheckTrajectory(const io::Trajectory& traj, const std::string& role) {
  if (traj.samples.empty()) throw io::InputError(traj.path, role + " has no poses");
  for (size_t i = 0; i < traj.samples.size(); ++i) {
    const io::StampedPose& s = traj.samples[i];
    if (!s.finite) throw io::InputError(traj.path, Where(s) + "pose has non-finite values");
    if (i > 0 && s.timestamp == traj.samples[i - 1].timestamp) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "timestamp %.6f", s.timestamp);
      throw io::InputError(
          traj.path, Where(s) + buf + " repeats (" + Where(traj.samples[i - 1]) + "same stamp)");
    }
  }
}

std::string Range(const io::Trajectory& traj) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%zu stamps, %.3f to %.3f s", traj.samples.size(),
                traj.samples.front().timestamp, traj.samples.back().timestamp);
  return buf;
}

/// Error for too few associated pairs, with both sides' stamp counts and time ranges.
io::InputError TooFewPairs(const io::Trajectory& gt, const io::Trajectory& est, size_t pairs,
                           double max_time_diff_s) {
  char head[160];
  std::snprintf(head, sizeof(head), "%zu estimated pose(s) within %.3f s of a ground-truth pose",
                pairs, max_time_diff_s);
  const std::string need = pairs == 0 ? "" : " (at least 3 are needed)";
  return io::InputError(est.path, std::string(head) + need + "; estimate: " + Range(est) +
                                      "; ground truth " + gt.path + ": " + Range(gt));
}

/// Index in ascending `t` of the element closest to `target` (t non-empty).
size_t ClosestIndex(const std::vector<double>& t, double target) {
  const auto it = std::lower_bound(t.begin(), t.end(), target);
  if (it == t.begin()) return 0;
  if (it == t.end()) return t.size() - 1;
  const size_t hi = static_cast<size_t>(it - t.begin());
  return (t[hi] - target < target - t[hi - 1]) ? hi : hi - 1;
}

/// Rotation angle of `R` in radians, accurate for small angles.
double AngleOf(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

nlohmann::ordered_json StatsJson(const ErrorStats& s) {
  if (s.count == 0) return nullptr;
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

}  // namespace

void TrajectoryEvalConfig::Validate() const {
  if (!PositiveFinite(max_time_diff_s))
    throw std::invalid_argument("max_time_diff_s (--max-time-diff-s) must be > 0 s, got " +
                                std::to_string(max_time_diff_s));
  if (!PositiveFinite(rpe_delta_s))
    throw std::invalid_argument("rpe_delta_s (--rpe-delta-s) must be > 0 s, got " +
                                std::to_string(rpe_delta_s));
}

Eigen::Vector3d TrajectoryAlignment::Apply(const Eigen::Vector3d& p_estworld) const {
  return T_gtworld_estworld.linear() * (scale * p_estworld) + T_gtworld_estworld.translation();
}

Eigen::Isometry3d TrajectoryAlignment::Apply(const Eigen::Isometry3d& T_estworld_camera) const {
  Eigen::Isometry3d T_gtworld_camera = Eigen::Isometry3d::Identity();
  T_gtworld_camera.linear() = T_gtworld_estworld.linear() * T_estworld_camera.linear();
  T_gtworld_camera.translation() = Apply(Eigen::Vector3d(T_estworld_camera.translation()));
  return T_gtworld_camera;
}

std::vector<TimePair> AssociateByTime(const io::Trajectory& gt, const io::Trajectory& est,
                                      double max_time_diff_s) {
  std::vector<double> t_gt;
  for (const auto& s : gt.samples) t_gt.push_back(s.timestamp);
  // Candidates (|dt|, gt index, est index): only gt stamps inside each est stamp's window.
  std::vector<std::tuple<double, size_t, size_t>> candidates;
  for (size_t e = 0; e < est.samples.size(); ++e) {
    const double t = est.samples[e].timestamp;
    auto it = std::lower_bound(t_gt.begin(), t_gt.end(), t - max_time_diff_s);
    for (; it != t_gt.end() && *it < t + max_time_diff_s; ++it) {
      const double dt = std::abs(*it - t);
      if (dt < max_time_diff_s) candidates.emplace_back(dt, it - t_gt.begin(), e);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> gt_used(gt.samples.size(), false), est_used(est.samples.size(), false);
  std::vector<TimePair> pairs;
  for (const auto& [dt, g, e] : candidates) {
    if (gt_used[g] || est_used[e]) continue;
    gt_used[g] = est_used[e] = true;
    pairs.push_back({g, e});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const TimePair& a, const TimePair& b) { return a.gt < b.gt; });
  return pairs;
}

TrajectoryAlignment AlignUmeyama(const std::vector<Eigen::Vector3d>& p_gt,
                                 const std::vector<Eigen::Vector3d>& p_est, bool with_scale) {
  if (p_gt.size() != p_est.size())
    throw std::invalid_argument("AlignUmeyama: point lists differ in size");
  if (p_gt.size() < 3) throw std::invalid_argument("AlignUmeyama: needs at least 3 points");
  const double n = static_cast<double>(p_gt.size());
  Eigen::Vector3d mean_gt = Eigen::Vector3d::Zero(), mean_est = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p_gt.size(); ++i) {
    mean_gt += p_gt[i] / n;
    mean_est += p_est[i] / n;
  }
  // Cross-covariance sum (p_gt - mean)(p_est - mean)^T and the estimate's variance.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var_est = 0.0;
  for (size_t i = 0; i < p_gt.size(); ++i) {
    cov += (p_gt[i] - mean_gt) * (p_est[i] - mean_est).transpose() / n;
    var_est += (p_est[i] - mean_est).squaredNorm() / n;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sign = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) sign.z() = -1.0;
  TrajectoryAlignment a;
  const Eigen::Matrix3d R = svd.matrixU() * sign.asDiagonal() * svd.matrixV().transpose();
  if (with_scale) {
    if (!(var_est > 1e-18))
      throw std::invalid_argument("AlignUmeyama: the estimated points all coincide (no scale)");
    a.scale = svd.singularValues().dot(sign) / var_est;
  }
  a.T_gtworld_estworld.linear() = R;
  a.T_gtworld_estworld.translation() = mean_gt - a.scale * R * mean_est;
  return a;
}

ErrorStats ComputeErrorStats(std::vector<double> errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  double sum = 0.0, sum_sq = 0.0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean) / n;
  s.std = std::sqrt(var);
  std::sort(errors.begin(), errors.end());
  s.min = errors.front();
  s.max = errors.back();
  const size_t mid = errors.size() / 2;
  s.median = errors.size() % 2 == 1 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  return s;
}

std::vector<double> ComputeAte(const std::vector<Eigen::Vector3d>& p_gt,
                               const std::vector<Eigen::Vector3d>& p_est,
                               const TrajectoryAlignment& alignment) {
  if (p_gt.size() != p_est.size())
    throw std::invalid_argument("ComputeAte: point lists differ in size");
  std::vector<double> errors;
  errors.reserve(p_gt.size());
  for (size_t i = 0; i < p_gt.size(); ++i)
    errors.push_back((p_gt[i] - alignment.Apply(p_est[i])).norm());
  return errors;
}

RpeResult ComputeRpe(const std::vector<double>& t_gt,
                     const std::vector<Eigen::Isometry3d>& T_world_gt,
                     const std::vector<Eigen::Isometry3d>& T_world_est, double delta_s,
                     double tolerance_s) {
  if (t_gt.size() != T_world_gt.size() || t_gt.size() != T_world_est.size())
    throw std::invalid_argument("ComputeRpe: stamps and pose lists differ in size");
  RpeResult r;
  r.delta_s = delta_s;
  std::vector<double> trans, rot;
  for (size_t i = 0; i < t_gt.size(); ++i) {
    const size_t j = ClosestIndex(t_gt, t_gt[i] + delta_s);
    if (j <= i || std::abs(t_gt[j] - (t_gt[i] + delta_s)) > tolerance_s) continue;
    const Eigen::Isometry3d gt_ij = T_world_gt[i].inverse() * T_world_gt[j];
    const Eigen::Isometry3d est_ij = T_world_est[i].inverse() * T_world_est[j];
    const Eigen::Isometry3d E = gt_ij.inverse() * est_ij;
    trans.push_back(E.translation().norm());
    rot.push_back(AngleOf(E.linear()) * kRadToDeg);
  }
  r.trans_m = ComputeErrorStats(std::move(trans));
  r.rot_deg = ComputeErrorStats(std::move(rot));
  return r;
}

io::Trajectory ReadGroundTruthTrajectory(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return io::ReadTumTrajectory(path);
  const fs::path tum = fs::path(path) / "groundtruth.txt";
  if (fs::exists(tum, ec)) return io::ReadTumTrajectory(tum.string());
  return io::ReadSevenScenesPoses(path);
}

io::Trajectory ReadEstimatedTrajectory(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return io::ReadTumTrajectory(path);
  return io::ReadTumTrajectory((fs::path(path) / "trajectory.txt").string());
}

TrajectoryMetrics EvaluateTrajectory(const io::Trajectory& gt, const io::Trajectory& est,
                                     const TrajectoryEvalConfig& config) {
  config.Validate();
  CheckTrajectory(gt, "ground truth");
  CheckTrajectory(est, "estimated trajectory");
  TrajectoryMetrics m;
  m.gt_path = gt.path;
  m.est_path = est.path;
  m.config = config;
  m.gt_poses = gt.samples.size();
  m.est_poses = est.samples.size();
  m.gt_t0 = gt.samples.front().timestamp;
  m.gt_t1 = gt.samples.back().timestamp;
  m.est_t0 = est.samples.front().timestamp;
  m.est_t1 = est.samples.back().timestamp;
  m.pairs = AssociateByTime(gt, est, config.max_time_diff_s);
  if (m.pairs.size() < 3) throw TooFewPairs(gt, est, m.pairs.size(), config.max_time_diff_s);
  m.tracked_share = static_cast<double>(m.pairs.size()) / static_cast<double>(m.gt_poses);
  std::vector<Eigen::Vector3d> p_gt, p_est;
  for (const TimePair& p : m.pairs) {
    p_gt.push_back(gt.samples[p.gt].t_world_camera);
    p_est.push_back(est.samples[p.est].t_world_camera);
  }
  m.alignment = AlignUmeyama(p_gt, p_est, config.with_scale);
  m.ate_errors_m = ComputeAte(p_gt, p_est, m.alignment);
  m.ate_m = ComputeErrorStats(m.ate_errors_m);
  std::vector<double> t_gt;
  std::vector<Eigen::Isometry3d> T_gt, T_est;
  for (const TimePair& p : m.pairs) {
    t_gt.push_back(gt.samples[p.gt].timestamp);
    T_gt.push_back(PoseOf(gt.samples[p.gt]));
    T_est.push_back(m.alignment.Apply(PoseOf(est.samples[p.est])));
  }
  m.rpe = ComputeRpe(t_gt, T_gt, T_est, config.rpe_delta_s, config.max_time_diff_s);
  return m;
}

std::string FormatTrajectoryTable(const TrajectoryMetrics& m) {
  std::string out;
  char buf[512];
  auto row = [&](const char* name, const char* fmt, auto... v) {
    std::snprintf(buf, sizeof(buf), "%-22s", name);
    out += buf;
    std::snprintf(buf, sizeof(buf), fmt, v...);
    out += std::string(buf) + "\n";
  };
  row("ground truth", "%s (%zu poses, %.3f to %.3f s)", m.gt_path.c_str(), m.gt_poses, m.gt_t0,
      m.gt_t1);
  row("estimate", "%s (%zu poses, %.3f to %.3f s)", m.est_path.c_str(), m.est_poses, m.est_t0,
      m.est_t1);
  row("associated pairs", "%zu (|dt| < %.3f s)", m.pairs.size(), m.config.max_time_diff_s);
  row("tracked", "%.1f %% of the ground-truth poses", 100.0 * m.tracked_share);
  row("alignment", "%s, scale %.6f", m.config.with_scale ? "sim(3)" : "SE(3)", m.alignment.scale);
  const ErrorStats& a = m.ate_m;
  row("ATE RMSE [m]", "%.4f  [%.1f %%]", a.rmse, 100.0 * m.tracked_share);
  row("ATE mean/median [m]", "%.4f / %.4f", a.mean, a.median);
  row("ATE std/min/max [m]", "%.4f / %.4f / %.4f", a.std, a.min, a.max);
  const RpeResult& r = m.rpe;
  if (r.trans_m.count == 0) {
    row("RPE", "n/a (no pairs %.3g s apart)", r.delta_s);
  } else {
    char name[64];
    std::snprintf(name, sizeof(name), "RPE trans RMSE [m/%gs]", r.delta_s);
    row(name, "%.4f  (%zu pairs)", r.trans_m.rmse, r.trans_m.count);
    std::snprintf(name, sizeof(name), "RPE rot RMSE [deg/%gs]", r.delta_s);
    row(name, "%.3f", r.rot_deg.rmse);
  }
  return out;
}

std::string TrajectoryMetricsJson(const TrajectoryMetrics& m) {
  const Eigen::Matrix3d R = m.alignment.T_gtworld_estworld.linear();
  const Eigen::Vector3d t = m.alignment.T_gtworld_estworld.translation();
  nlohmann::ordered_json j;
  j["gt"] = m.gt_path;
  j["est"] = m.est_path;
  j["gt_poses"] = m.gt_poses;
  j["est_poses"] = m.est_poses;
  j["gt_time_range_s"] = {m.gt_t0, m.gt_t1};
  j["est_time_range_s"] = {m.est_t0, m.est_t1};
  j["max_time_diff_s"] = m.config.max_time_diff_s;
  j["pairs"] = m.pairs.size();
  j["tracked_share"] = m.tracked_share;
  j["tracked_percent"] = 100.0 * m.tracked_share;
  j["alignment"] = {
      {"type", m.config.with_scale ? "sim3" : "se3"},
      {"scale", m.alignment.scale},
      {"rotation",
       {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
      {"translation_m", {t.x(), t.y(), t.z()}}};
  j["ate_m"] = StatsJson(m.ate_m);
  j["rpe"] = {{"delta_s", m.rpe.delta_s},
              {"pairs", m.rpe.trans_m.count},
              {"trans_m", StatsJson(m.rpe.trans_m)},
              {"rot_deg", StatsJson(m.rpe.rot_deg)}};
  return j.dump(2) + "\n";
}

}  // namespace strux::eval
