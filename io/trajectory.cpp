#include "io/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace strux::io {
namespace {

/// Parses a whole token as a double (strtod accepts "nan" and "inf", which we want to see).
bool ParseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

namespace {

/// "line N: ..." for messages.
std::string AtLine(int line, const std::string& what) {
  return "line " + std::to_string(line) + ": " + what;
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

/// One line "timestamp tx ty tz qx qy qz qw" into `p`; throws BadDatasetError otherwise.
StampedPose ParseLine(const std::string& line, int line_no, const std::string& path) {
  std::istringstream ss(line);
  std::string tok;
  double v[8];
  int n = 0;
  while (ss >> tok) {
    if (n == 8 || !ParseDouble(tok, v[n])) {
      n = -1;
      break;
    }
    ++n;
  }
  if (n != 8) {
    // Long lines are cut: the message must stay readable for a binary file given by mistake.
    const std::string shown = line.size() > 80 ? line.substr(0, 80) + "..." : line;
    throw BadDatasetError(
        path, AtLine(line_no, "expected 'timestamp tx ty tz qx qy qz qw', got '" + shown + "'"));
  }
  if (!std::isfinite(v[0])) throw BadDatasetError(path, AtLine(line_no, "non-finite timestamp"));
  StampedPose p;
  p.timestamp = v[0];
  p.line = line_no;
  p.t_world_camera = {v[1], v[2], v[3]};
  // TUM stores qx qy qz qw; Eigen's constructor takes w first.
  Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  const bool values_finite = p.t_world_camera.allFinite() && q.coeffs().allFinite();
  p.finite = values_finite && q.norm() > 1e-9;
  if (!values_finite) {
    p.problem = "pose has non-finite values";
  } else if (!p.finite) {
    p.problem = "quaternion has zero norm (qx qy qz qw = " + Num(v[4]) + " " + Num(v[5]) + " " +
                Num(v[6]) + " " + Num(v[7]) + ")";
  } else {
    q.normalize();
  }
  p.q_world_camera = q;
  return p;
}

/// Throws BadDatasetError unless `p` comes strictly after `prev` in time.
void CheckOrder(const StampedPose& prev, const StampedPose& p, const std::string& path) {
  if (p.timestamp > prev.timestamp) return;
  if (p.timestamp < prev.timestamp) {
    throw BadDatasetError(
        path, AtLine(p.line, "timestamp " + Num(p.timestamp) + " is before the previous line's " +
                                 Num(prev.timestamp) + " (line " + std::to_string(prev.line) +
                                 "); timestamps must increase"));
  }
  const bool same_pose = p.t_world_camera == prev.t_world_camera &&
                         p.q_world_camera.coeffs() == prev.q_world_camera.coeffs();
  throw BadDatasetError(
      path,
      AtLine(p.line, (same_pose ? "duplicate timestamp " : "conflicting poses for timestamp ") +
                         Num(p.timestamp) + " (also on line " + std::to_string(prev.line) +
                         (same_pose ? ")" : " with a different pose)")));
}

}  // namespace

Trajectory ParseTumTrajectory(std::istream& in, const std::string& path) {
  Trajectory traj;
  traj.path = path;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    StampedPose p = ParseLine(line, line_no, path);
    if (!traj.samples.empty()) CheckOrder(traj.samples.back(), p, path);
    traj.samples.push_back(std::move(p));
  }
  if (in.bad()) throw BadDatasetError(path, "read error");
  return traj;
}

Trajectory ReadTumTrajectory(const std::string& path) {
  RequireRegularFile<BadDatasetError>(path);
  std::ifstream in(path);
  if (!in) throw BadDatasetError(path, "cannot open trajectory file");
  return ParseTumTrajectory(in, path);
}

InterpolatedPose InterpolatePose(const Trajectory& trajectory, double t) {
  InterpolatedPose out;
  const auto& s = trajectory.samples;
  if (s.empty() || t < s.front().timestamp || t > s.back().timestamp) return out;
  // First sample with timestamp >= t; t is inside the range so `hi` exists.
  auto hi = std::lower_bound(s.begin(), s.end(), t,
                             [](const StampedPose& p, double time) { return p.timestamp < time; });
  auto lo = hi;
  if (hi->timestamp > t) lo = hi - 1;
  for (const auto* p : {&*lo, &*hi}) {
    if (!p->finite) {
      out.problem = "line " + std::to_string(p->line) + ": " +
                    (p->problem.empty() ? std::string("pose has non-finite values") : p->problem);
      return out;
    }
  }
  const double span = hi->timestamp - lo->timestamp;
  const double a = span > 0.0 ? (t - lo->timestamp) / span : 0.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = lo->q_world_camera.slerp(a, hi->q_world_camera).normalized().toRotationMatrix();
  T.translation() = (1.0 - a) * lo->t_world_camera + a * hi->t_world_camera;
  out.T_world_camera = T;
  return out;
}

std::string TumTrajectoryLine(double timestamp, const Eigen::Vector3d& t,
                              const Eigen::Quaterniond& q) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", timestamp, t.x(),
                t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& samples) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot open trajectory file for writing");
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : samples) {
    out << TumTrajectoryLine(p.timestamp, p.t_world_camera, p.q_world_camera);
  }
  if (!out) throw InputError(path, "write failed");
}

}  // namespace strux::io
