#include "strux/slam/factors.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "strux/slam/so3.hpp"

namespace strux::slam {
namespace {

using RowMajor3x3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

/// 1 / sigma, throwing std::invalid_argument naming `what` unless sigma is finite and > 0.
double InverseSigma(double sigma, const char* what) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw std::invalid_argument(std::string(what) + " must be finite and > 0, got " +
                                std::to_string(sigma));
  }
  return 1.0 / sigma;
}

Eigen::Vector3d UnitOrThrow(const Eigen::Vector3d& v, const char* what) {
  const double norm = v.norm();
  if (!(norm > 1e-12) || !std::isfinite(norm)) {
    throw std::invalid_argument(std::string(what) + " must be a finite non-zero vector");
  }
  return v / norm;
}

/// Unit normal of a plane block.
Eigen::Vector3d PlaneNormal(const double* plane) {
  return Eigen::Vector3d(plane[0], plane[1], plane[2]).normalized();
}

/// Row-major residuals x 4 ambient Jacobian of a plane block from the residuals x 3 tangent one.
template <int kRows>
void WritePlaneJacobian(const Eigen::Matrix<double, kRows, 3>& J_tangent, double* out) {
  Eigen::Map<Eigen::Matrix<double, kRows, 4, Eigen::RowMajor>> J(out);
  J.template leftCols<3>() = J_tangent;
  J.col(3).setZero();
}

/// Row-major residuals x 7 ambient Jacobian of a pose block from the residuals x 6 tangent one.
template <int kRows>
void WritePoseJacobian(const Eigen::Matrix<double, kRows, 6>& J_tangent, double* out) {
  Eigen::Map<Eigen::Matrix<double, kRows, 7, Eigen::RowMajor>> J(out);
  J.template leftCols<6>() = J_tangent;
  J.col(6).setZero();
}

}  // namespace

Eigen::Matrix3d PlaneSqrtInformation(double sigma_normal_rad, double sigma_offset_m) {
  const double wn = InverseSigma(sigma_normal_rad, "PlaneSqrtInformation: sigma_normal_rad");
  const double wd = InverseSigma(sigma_offset_m, "PlaneSqrtInformation: sigma_offset_m");
  return Eigen::Vector3d(wn, wn, wd).asDiagonal();
}

// ---------------------------------------------------------------------------------------------
// RgbdPointFactor

RgbdPointFactor::RgbdPointFactor(const Eigen::Vector2d& uv, double depth_m,
                                 const PinholeCamera& camera, double sigma_px, double sigma_depth_m)
    : uv_(uv),
      depth_m_(depth_m),
      camera_(camera),
      inv_sigma_px_(InverseSigma(sigma_px, "RgbdPointFactor: sigma_px")),
      inv_sigma_depth_(depth_m > 0.0 ? InverseSigma(sigma_depth_m, "RgbdPointFactor: sigma_depth_m")
                                     : 0.0) {}

bool RgbdPointFactor::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  const Eigen::Isometry3d T_cw = ParamsToPose(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> p_w(parameters[1]);
  const Eigen::Vector3d Rp = T_cw.linear() * p_w;
  const Eigen::Vector3d p_c = Rp + T_cw.translation();
  const double z = p_c.z();
  if (!(z >= 1e-3)) return false;
  const double inv_z = 1.0 / z;
  const bool has_depth = depth_m_ > 0.0;
  residuals[0] = (camera_.fx * p_c.x() * inv_z + camera_.cx - uv_.x()) * inv_sigma_px_;
  residuals[1] = (camera_.fy * p_c.y() * inv_z + camera_.cy - uv_.y()) * inv_sigma_px_;
  residuals[2] = has_depth ? (z - depth_m_) * inv_sigma_depth_ : 0.0;
  if (jacobians == nullptr) return true;

  // d r / d p_c (whitened).
  Eigen::Matrix3d J_pc;
  J_pc << camera_.fx * inv_z, 0.0, -camera_.fx * p_c.x() * inv_z * inv_z,  //
      0.0, camera_.fy * inv_z, -camera_.fy * p_c.y() * inv_z * inv_z,      //
      0.0, 0.0, 1.0;
  J_pc.topRows<2>() *= inv_sigma_px_;
  J_pc.row(2) *= has_depth ? inv_sigma_depth_ : 0.0;
  if (jacobians[0] != nullptr) {
    // p_c' = Exp(dtheta) R p_w + t + dt: d p_c = dt - [R p_w]x dtheta.
    Eigen::Matrix<double, 3, 6> J_pose;
    J_pose.leftCols<3>() = J_pc;
    J_pose.rightCols<3>() = -J_pc * Hat(Rp);
    WritePoseJacobian<3>(J_pose, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMajor3x3> J(jacobians[1]);
    J = J_pc * T_cw.linear();
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// PlaneObservationFactor

PlaneObservationFactor::PlaneObservationFactor(const Plane& plane_cam,
                                               const Eigen::Matrix3d& sqrt_information)
    : n_obs_(UnitOrThrow(plane_cam.normal, "PlaneObservationFactor: plane_cam.normal")),
      d_obs_(plane_cam.d),
      basis_obs_(TangentBasis(n_obs_)),
      sqrt_information_(sqrt_information) {
  if (!sqrt_information.allFinite() || !std::isfinite(d_obs_)) {
    throw std::invalid_argument("PlaneObservationFactor: non-finite plane_cam or sqrt_information");
  }
}

bool PlaneObservationFactor::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  const Eigen::Isometry3d T_cw = ParamsToPose(parameters[0]);
  const Eigen::Matrix3d& R = T_cw.linear();
  const Eigen::Vector3d& t = T_cw.translation();
  const Eigen::Vector3d n_w = PlaneNormal(parameters[1]);
  const double d_w = parameters[1][3];
  const Eigen::Vector3d n_c = R * n_w;
  const double d_c = d_w - n_c.dot(t);
  Eigen::Vector3d raw;
  raw.head<2>() = basis_obs_.transpose() * n_c;
  raw(2) = d_c - d_obs_;
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r = sqrt_information_ * raw;
  if (jacobians == nullptr) return true;

  if (jacobians[0] != nullptr) {
    // n_c' = n_c - [n_c]x dtheta;  d_c' = d_c - n_c . dt + t^T [n_c]x dtheta.
    const Eigen::Matrix3d n_hat = Hat(n_c);
    Eigen::Matrix<double, 3, 6> J;
    J.topLeftCorner<2, 3>().setZero();
    J.topRightCorner<2, 3>() = -basis_obs_.transpose() * n_hat;
    J.block<1, 3>(2, 0) = -n_c.transpose();
    J.block<1, 3>(2, 3) = t.transpose() * n_hat;
    WritePoseJacobian<3>(sqrt_information_ * J, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    // n_w' = n_w + B_w [a b]^T to first order;  d_w' = d_w + dd.
    const Eigen::Matrix<double, 3, 2> dnc = R * TangentBasis(n_w);
    Eigen::Matrix3d J;
    J.topLeftCorner<2, 2>() = basis_obs_.transpose() * dnc;
    J.topRightCorner<2, 1>().setZero();
    J.block<1, 2>(2, 0) = -t.transpose() * dnc;
    J(2, 2) = 1.0;
    WritePlaneJacobian<3>(sqrt_information_ * J, jacobians[1]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// PointOnPlaneFactor

PointOnPlaneFactor::PointOnPlaneFactor(double sigma_m)
    : inv_sigma_(InverseSigma(sigma_m, "PointOnPlaneFactor: sigma_m")) {}

bool PointOnPlaneFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p_w(parameters[0]);
  const Eigen::Vector3d n = PlaneNormal(parameters[1]);
  residuals[0] = (n.dot(p_w) + parameters[1][3]) * inv_sigma_;
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 1, 3, Eigen::RowMajor>> J(jacobians[0]);
    J = inv_sigma_ * n.transpose();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Matrix<double, 1, 3> J;
    J.head<2>() = inv_sigma_ * p_w.transpose() * TangentBasis(n);
    J(2) = inv_sigma_;
    WritePlaneJacobian<1>(J, jacobians[1]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// PlaneNormalPriorFactor, HorizontalNormalFactor

PlaneNormalPriorFactor::PlaneNormalPriorFactor(const Eigen::Vector3d& direction_world,
                                               double sigma_rad)
    : basis_(TangentBasis(UnitOrThrow(direction_world, "PlaneNormalPriorFactor: direction"))),
      inv_sigma_(InverseSigma(sigma_rad, "PlaneNormalPriorFactor: sigma_rad")) {}

bool PlaneNormalPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  const Eigen::Vector3d n = PlaneNormal(parameters[0]);
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = inv_sigma_ * basis_.transpose() * n;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Matrix<double, 2, 3> J;
    J.leftCols<2>() = inv_sigma_ * basis_.transpose() * TangentBasis(n);
    J.col(2).setZero();
    WritePlaneJacobian<2>(J, jacobians[0]);
  }
  return true;
}

HorizontalNormalFactor::HorizontalNormalFactor(const Eigen::Vector3d& up_world, double sigma_rad)
    : up_(UnitOrThrow(up_world, "HorizontalNormalFactor: up_world")),
      inv_sigma_(InverseSigma(sigma_rad, "HorizontalNormalFactor: sigma_rad")) {}

bool HorizontalNormalFactor::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  const Eigen::Vector3d n = PlaneNormal(parameters[0]);
  residuals[0] = inv_sigma_ * up_.dot(n);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Matrix<double, 1, 3> J;
    J.head<2>() = inv_sigma_ * up_.transpose() * TangentBasis(n);
    J(2) = 0.0;
    WritePlaneJacobian<1>(J, jacobians[0]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// PerpendicularPlanesFactor, ParallelPlanesFactor

PerpendicularPlanesFactor::PerpendicularPlanesFactor(double sigma_rad)
    : inv_sigma_(InverseSigma(sigma_rad, "PerpendicularPlanesFactor: sigma_rad")) {}

bool PerpendicularPlanesFactor::Evaluate(double const* const* parameters, double* residuals,
                                         double** jacobians) const {
  const Eigen::Vector3d n_a = PlaneNormal(parameters[0]);
  const Eigen::Vector3d n_b = PlaneNormal(parameters[1]);
  residuals[0] = inv_sigma_ * n_a.dot(n_b);
  if (jacobians == nullptr) return true;
  for (int k = 0; k < 2; ++k) {
    if (jacobians[k] == nullptr) continue;
    const Eigen::Vector3d& n_self = k == 0 ? n_a : n_b;
    const Eigen::Vector3d& n_other = k == 0 ? n_b : n_a;
    Eigen::Matrix<double, 1, 3> J;
    J.head<2>() = inv_sigma_ * n_other.transpose() * TangentBasis(n_self);
    J(2) = 0.0;
    WritePlaneJacobian<1>(J, jacobians[k]);
  }
  return true;
}

ParallelPlanesFactor::ParallelPlanesFactor(bool opposite, double sigma_rad)
    : sign_(opposite ? -1.0 : 1.0),
      inv_sigma_(InverseSigma(sigma_rad, "ParallelPlanesFactor: sigma_rad")) {}

bool ParallelPlanesFactor::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const Eigen::Vector3d n_a = PlaneNormal(parameters[0]);
  const Eigen::Vector3d n_b = PlaneNormal(parameters[1]);
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r = inv_sigma_ * (n_a - sign_ * n_b);
  if (jacobians == nullptr) return true;
  for (int k = 0; k < 2; ++k) {
    if (jacobians[k] == nullptr) continue;
    const double scale = k == 0 ? inv_sigma_ : -sign_ * inv_sigma_;
    Eigen::Matrix3d J;
    J.leftCols<2>() = scale * TangentBasis(k == 0 ? n_a : n_b);
    J.col(2).setZero();
    WritePlaneJacobian<3>(J, jacobians[k]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// RoomCentreFactor

RoomCentreFactor::RoomCentreFactor(double sigma_m)
    : inv_sigma_(InverseSigma(sigma_m, "RoomCentreFactor: sigma_m")) {}

bool RoomCentreFactor::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> c(parameters[0]);
  const Eigen::Vector3d n_a = PlaneNormal(parameters[1]);
  const Eigen::Vector3d n_b = PlaneNormal(parameters[2]);
  const double dist_a = n_a.dot(c) + parameters[1][3];
  const double dist_b = n_b.dot(c) + parameters[2][3];
  residuals[0] = inv_sigma_ * (dist_a - dist_b);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 1, 3, Eigen::RowMajor>> J(jacobians[0]);
    J = inv_sigma_ * (n_a - n_b).transpose();
  }
  for (int k = 0; k < 2; ++k) {
    if (jacobians[1 + k] == nullptr) continue;
    const double scale = k == 0 ? inv_sigma_ : -inv_sigma_;
    Eigen::Matrix<double, 1, 3> J;
    J.head<2>() = scale * c.transpose() * TangentBasis(k == 0 ? n_a : n_b);
    J(2) = scale;
    WritePlaneJacobian<1>(J, jacobians[1 + k]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// RelativePoseFactor

RelativePoseFactor::RelativePoseFactor(const Eigen::Isometry3d& T_a_b,
                                       const Eigen::Matrix<double, 6, 6>& sqrt_information)
    : R_meas_(Exp(Log(T_a_b.linear()))),
      t_meas_(T_a_b.translation()),
      sqrt_information_(sqrt_information) {
  if (!sqrt_information.allFinite() || !T_a_b.matrix().allFinite()) {
    throw std::invalid_argument("RelativePoseFactor: non-finite T_a_b or sqrt_information");
  }
}

bool RelativePoseFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Eigen::Isometry3d T_a = ParamsToPose(parameters[0]);
  const Eigen::Isometry3d T_b = ParamsToPose(parameters[1]);
  const Eigen::Matrix3d R_ab = T_a.linear() * T_b.linear().transpose();
  const Eigen::Vector3d R_ab_tb = R_ab * T_b.translation();
  const Eigen::Matrix3d Rm_T = R_meas_.transpose();
  const Eigen::Matrix3d R_E = Rm_T * R_ab;
  const Eigen::Vector3d phi = Log(R_E);
  Eigen::Matrix<double, 6, 1> raw;
  raw.head<3>() = Rm_T * (T_a.translation() - R_ab_tb - t_meas_);
  raw.tail<3>() = phi;
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
  r = sqrt_information_ * raw;
  if (jacobians == nullptr) return true;

  if (jacobians[0] != nullptr) {
    // R_E' = Exp(Rm^T dtheta_a) R_E;  t_E' = t_E + Rm^T dt_a + Rm^T [R_ab t_b]x dtheta_a.
    Eigen::Matrix<double, 6, 6> J;
    J.topLeftCorner<3, 3>() = Rm_T;
    J.topRightCorner<3, 3>() = Rm_T * Hat(R_ab_tb);
    J.bottomLeftCorner<3, 3>().setZero();
    J.bottomRightCorner<3, 3>() = LeftJacobianInverse(phi) * Rm_T;
    WritePoseJacobian<6>(sqrt_information_ * J, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    // R_E' = R_E Exp(-dtheta_b);  t_E' = t_E - Rm^T R_ab dt_b - Rm^T R_ab [t_b]x dtheta_b.
    const Eigen::Matrix3d Rm_T_R_ab = Rm_T * R_ab;
    Eigen::Matrix<double, 6, 6> J;
    J.topLeftCorner<3, 3>() = -Rm_T_R_ab;
    J.topRightCorner<3, 3>() = -Rm_T_R_ab * Hat(T_b.translation());
    J.bottomLeftCorner<3, 3>().setZero();
    J.bottomRightCorner<3, 3>() = -RightJacobianInverse(phi);
    WritePoseJacobian<6>(sqrt_information_ * J, jacobians[1]);
  }
  return true;
}

}  // namespace strux::slam
