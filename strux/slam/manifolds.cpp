#include "strux/slam/manifolds.hpp"

#include <cmath>

#include "strux/slam/so3.hpp"

namespace strux::slam {
namespace {

Eigen::Quaterniond QuaternionFromParams(const double* params) {
  return Eigen::Quaterniond(params[6], params[3], params[4], params[5]).normalized();
}

/// Point of the unit sphere reached from unit `n` along the tangent vector `v` (v . n = 0).
Eigen::Vector3d SphereExp(const Eigen::Vector3d& n, const Eigen::Vector3d& v) {
  const double theta = v.norm();
  const double sinc = theta < 1e-6 ? 1.0 - theta * theta / 6.0 : std::sin(theta) / theta;
  return (std::cos(theta) * n + sinc * v).normalized();
}

/// Tangent vector v at unit `n` with SphereExp(n, v) = `m` (unit), |v| in [0, pi].
Eigen::Vector3d SphereLog(const Eigen::Vector3d& n, const Eigen::Vector3d& m) {
  const double c = n.dot(m);
  const Eigen::Vector3d w = m - c * n;
  const double s = w.norm();
  const double theta = std::atan2(s, c);
  const double k = s < 1e-12 ? 1.0 : theta / s;
  return k * w;
}

template <int kAmbient, int kTangent>
void WriteIdentityPlusJacobian(double* jacobian) {
  Eigen::Map<Eigen::Matrix<double, kAmbient, kTangent, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.template topRows<kTangent>().setIdentity();
}

template <int kAmbient, int kTangent>
void WriteIdentityMinusJacobian(double* jacobian) {
  Eigen::Map<Eigen::Matrix<double, kTangent, kAmbient, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.template leftCols<kTangent>().setIdentity();
}

}  // namespace

std::array<double, 7> PoseToParams(const Eigen::Isometry3d& T_camera_world) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(T_camera_world.linear()).normalized();
  const Eigen::Vector3d& t = T_camera_world.translation();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

Eigen::Isometry3d ParamsToPose(const double* params) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = QuaternionFromParams(params).toRotationMatrix();
  T.translation() = Eigen::Vector3d(params[0], params[1], params[2]);
  return T;
}

std::array<double, 4> PlaneToParams(const Plane& plane) {
  const Eigen::Vector3d n = plane.normal.normalized();
  return {n.x(), n.y(), n.z(), plane.d};
}

Plane ParamsToPlane(const double* params) {
  return {Eigen::Vector3d(params[0], params[1], params[2]).normalized(), params[3]};
}

Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d diagonal = Eigen::Vector3d::Ones() / std::sqrt(3.0);
  const Eigen::Vector3d axis =
      std::abs(n.dot(diagonal)) > 0.9 ? Eigen::Vector3d(1.0, -1.0, 0.0) / std::sqrt(2.0) : diagonal;
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = axis.cross(n).normalized();
  B.col(1) = n.cross(B.col(0));
  return B;
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Quaterniond q = QuaternionFromParams(x);
  const Eigen::Map<const Eigen::Vector3d> dt(delta);
  const Eigen::Map<const Eigen::Vector3d> dtheta(delta + 3);
  const Eigen::Quaterniond q_new = (ExpQuaternion(dtheta) * q).normalized();
  for (int i = 0; i < 3; ++i) x_plus_delta[i] = x[i] + dt[i];
  x_plus_delta[3] = q_new.x();
  x_plus_delta[4] = q_new.y();
  x_plus_delta[5] = q_new.z();
  x_plus_delta[6] = q_new.w();
  return true;
}

bool PoseManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  WriteIdentityPlusJacobian<kPoseParams, kPoseTangent>(jacobian);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Quaterniond q_x = QuaternionFromParams(x);
  const Eigen::Quaterniond q_y = QuaternionFromParams(y);
  const Eigen::Vector3d dtheta = LogQuaternion(q_y * q_x.conjugate());
  for (int i = 0; i < 3; ++i) y_minus_x[i] = y[i] - x[i];
  for (int i = 0; i < 3; ++i) y_minus_x[3 + i] = dtheta[i];
  return true;
}

bool PoseManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  WriteIdentityMinusJacobian<kPoseParams, kPoseTangent>(jacobian);
  return true;
}

bool PlaneManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Vector3d n = Eigen::Vector3d(x[0], x[1], x[2]).normalized();
  const Eigen::Vector3d v = TangentBasis(n) * Eigen::Vector2d(delta[0], delta[1]);
  const Eigen::Vector3d n_new = SphereExp(n, v);
  for (int i = 0; i < 3; ++i) x_plus_delta[i] = n_new[i];
  x_plus_delta[3] = x[3] + delta[2];
  return true;
}

bool PlaneManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  WriteIdentityPlusJacobian<kPlaneParams, kPlaneTangent>(jacobian);
  return true;
}

bool PlaneManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Vector3d n_x = Eigen::Vector3d(x[0], x[1], x[2]).normalized();
  const Eigen::Vector3d n_y = Eigen::Vector3d(y[0], y[1], y[2]).normalized();
  const Eigen::Vector2d ab = TangentBasis(n_x).transpose() * SphereLog(n_x, n_y);
  y_minus_x[0] = ab[0];
  y_minus_x[1] = ab[1];
  y_minus_x[2] = y[3] - x[3];
  return true;
}

bool PlaneManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  WriteIdentityMinusJacobian<kPlaneParams, kPlaneTangent>(jacobian);
  return true;
}

}  // namespace strux::slam
