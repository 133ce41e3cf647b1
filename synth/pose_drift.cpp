#include "synth/pose_drift.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "synth/random.hpp"

namespace strux::synth {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Three independent standard normal variates.
Eigen::Vector3d NormalVector(Rng& rng) {
  const double x = rng.Normal(), y = rng.Normal(), z = rng.Normal();
  return {x, y, z};
}

/// A random unit vector (isotropic).
Eigen::Vector3d UnitVector(Rng& rng) {
  for (;;) {
    const Eigen::Vector3d v = NormalVector(rng);
    if (v.norm() > 1e-6) return v.normalized();
  }
}

}  // namespace

void PoseDriftConfig::Validate() const {
  auto check = [](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0.0)) {
      throw std::invalid_argument(std::string("PoseDriftConfig: ") + name +
                                  " must be finite and >= 0");
    }
  };
  check(trans_cm_per_m, "trans_cm_per_m");
  check(yaw_deg_per_m, "yaw_deg_per_m");
  check(tilt_deg_per_m, "tilt_deg_per_m");
  check(wander_per_sqrt_m, "wander_per_sqrt_m");
}

DriftedPoses ApplyPoseDrift(const std::vector<Eigen::Isometry3d>& T_world_camera,
                            const PoseDriftConfig& config, uint64_t seed) {
  config.Validate();
  DriftedPoses out;
  if (T_world_camera.empty()) return out;
  Rng rng(Hash64(seed, 0xD21F7ull));
  const double trans_rate = config.trans_cm_per_m / 100.0;
  const double yaw_rate = config.yaw_deg_per_m * kDeg, tilt_rate = config.tilt_deg_per_m * kDeg;
  Eigen::Vector3d dir = UnitVector(rng);         // translation drift direction
  double yaw_phase = rng.Uniform(0, 2 * M_PI);   // yaw drift rate = yaw_rate cos(yaw_phase)
  double tilt_phase = rng.Uniform(0, 2 * M_PI);  // horizontal direction of the tilt drift
  Eigen::Vector3d err = Eigen::Vector3d::Zero();
  Eigen::Vector2d tilt = Eigen::Vector2d::Zero();  // tilt axis x angle, horizontal world plane
  double yaw = 0.0, walked = 0.0;
  for (size_t i = 0; i < T_world_camera.size(); ++i) {
    const Eigen::Isometry3d& T = T_world_camera[i];
    if (i > 0) {
      const double ds = (T.translation() - T_world_camera[i - 1].translation()).norm();
      const double wander = config.wander_per_sqrt_m * std::sqrt(ds);
      dir = (dir + wander * NormalVector(rng)).normalized();
      yaw_phase += wander * rng.Normal();
      tilt_phase += wander * rng.Normal();
      walked += ds;
      err += trans_rate * ds * dir;
      yaw += yaw_rate * ds * std::cos(yaw_phase);
      tilt += tilt_rate * ds * Eigen::Vector2d(std::cos(tilt_phase), std::sin(tilt_phase));
    }
    Eigen::Matrix3d R_drift = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (tilt.norm() > 0.0) {
      const Eigen::Vector3d axis(tilt.x() / tilt.norm(), tilt.y() / tilt.norm(), 0.0);
      R_drift = R_drift * Eigen::AngleAxisd(tilt.norm(), axis).toRotationMatrix();
    }
    Eigen::Isometry3d D = T;
    D.linear() = R_drift * T.linear();
    D.translation() = T.translation() + err;
    out.T_world_camera.push_back(D);
    out.walked_m.push_back(walked);
    out.trans_error_m.push_back(err);
    out.yaw_error_rad.push_back(yaw);
    out.tilt_error_rad.push_back(tilt.norm());
  }
  return out;
}

}  // namespace strux::synth
