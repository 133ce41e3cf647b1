#pragma once
/// \file so3.hpp
/// Small SO(3) helpers for the SLAM factors: hat operator, exponential and logarithm maps (as
/// rotation matrices and as unit quaternions) and the right/left Jacobians and their inverses.
///
/// Conventions: a rotation vector w (radians) has angle |w| and axis w / |w|; Exp(w) rotates by
/// |w| about that axis (right-handed). For small perturbations
///   Exp(w + dw) ~= Exp(w) Exp(Jr(w) dw) ~= Exp(Jl(w) dw) Exp(w),
///   Log(Exp(dv) R) ~= Log(R) + Jl^-1(Log R) dv,   Log(R Exp(dv)) ~= Log(R) + Jr^-1(Log R) dv,
/// with Jl(w) = Jr(-w). All functions are exact (closed form) with Taylor expansions near 0 and
/// stay accurate up to angles of pi (Log uses the quaternion form, well conditioned at pi).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace strux::slam {

/// Skew-symmetric matrix [w]x with [w]x v = w x v.
inline Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

/// Unit quaternion of the rotation vector `w` (radians).
inline Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  const double half = 0.5 * theta;
  // sin(theta/2)/theta, Taylor below 1e-4 rad (error < 1e-17).
  const double k = theta < 1e-4 ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  return Eigen::Quaterniond(std::cos(half), k * w.x(), k * w.y(), k * w.z());
}

/// Rotation vector (radians, angle in [0, pi]) of the unit quaternion `q` (need not have w >= 0;
/// q and -q give the same result).
inline Eigen::Vector3d LogQuaternion(const Eigen::Quaterniond& q) {
  Eigen::Vector3d v = q.vec();
  double w = q.w();
  if (w < 0.0) {
    v = -v;
    w = -w;
  }
  const double s = v.norm();
  // theta = 2 atan2(s, w); factor theta / s with a Taylor expansion for tiny s (w ~ 1).
  const double k = s < 1e-8 ? 2.0 / w * (1.0 - s * s / (3.0 * w * w)) : 2.0 * std::atan2(s, w) / s;
  return k * v;
}

/// Rotation matrix Exp(w) (Rodrigues), `w` in radians.
inline Eigen::Matrix3d Exp(const Eigen::Vector3d& w) { return ExpQuaternion(w).toRotationMatrix(); }

/// Rotation vector Log(R) (radians, angle in [0, pi]) of the rotation matrix `R`.
/// Precondition: R orthonormal with det +1 (it is re-orthonormalised through a quaternion).
inline Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  return LogQuaternion(Eigen::Quaterniond(R).normalized());
}

/// Right Jacobian of SO(3): Exp(w + dw) ~= Exp(w) Exp(Jr(w) dw).
inline Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  const Eigen::Matrix3d W = Hat(w);
  double a, b;  // Jr = I - a W + b W^2.
  if (t2 < 1e-8) {
    a = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  return Eigen::Matrix3d::Identity() - a * W + b * W * W;
}

/// Inverse of the right Jacobian: Log(Exp(w) Exp(dv)) ~= w + Jr^-1(w) dv.
/// Precondition: |w| < 2 pi (it is singular at 2 pi; Log never returns more than pi).
inline Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  const Eigen::Matrix3d W = Hat(w);
  double c;  // Jr^-1 = I + W / 2 + c W^2.
  if (t2 < 1e-8) {
    c = 1.0 / 12.0 + t2 / 720.0;
  } else {
    const double t = std::sqrt(t2);
    // (1 + cos t) / (2 t sin t) written with half angles: well defined up to t = pi.
    c = 1.0 / t2 - std::cos(0.5 * t) / (2.0 * t * std::sin(0.5 * t));
  }
  return Eigen::Matrix3d::Identity() + 0.5 * W + c * W * W;
}

/// Left Jacobian Jl(w) = Jr(-w): Exp(w + dw) ~= Exp(Jl(w) dw) Exp(w).
inline Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& w) { return RightJacobian(-w); }

/// Inverse of the left Jacobian: Log(Exp(dv) Exp(w)) ~= w + Jl^-1(w) dv. Same precondition as
/// RightJacobianInverse.
inline Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& w) {
  return RightJacobianInverse(-w);
}

}  // namespace strux::slam
