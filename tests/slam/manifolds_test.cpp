// Tests of strux/slam/so3.hpp and strux/slam/manifolds.hpp: SO(3) maps and Jacobians against
// numeric differentiation, the tangent basis, and the pose and plane manifolds (round trips,
// unit norms, Jacobian shapes) at random states and at the states that break naive
// parametrisations (axis-aligned normals, rotations near 180 degrees).

#include "strux/slam/manifolds.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "strux/geometry/random.hpp"
#include "strux/slam/so3.hpp"

namespace strux::slam {
namespace {

using Plus76 = Eigen::Matrix<double, 7, 6>;
using Minus67 = Eigen::Matrix<double, 6, 7>;
using Plus43 = Eigen::Matrix<double, 4, 3>;
using Minus34 = Eigen::Matrix<double, 3, 4>;

Eigen::Vector3d RandomUnit(Rng& rng) {
  Eigen::Vector3d v(rng.Normal(), rng.Normal(), rng.Normal());
  while (v.norm() < 1e-6) v = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  return v.normalized();
}

Eigen::Quaterniond RandomRotation(Rng& rng) {
  Eigen::Vector4d v(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  v.normalize();
  return Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
}

/// The 6 axis directions, the 8 diagonals and random directions; near-axis ones too.
std::vector<Eigen::Vector3d> TestNormals(Rng& rng) {
  std::vector<Eigen::Vector3d> normals;
  for (int axis = 0; axis < 3; ++axis) {
    for (double s : {1.0, -1.0}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = s;
      normals.push_back(n);
      normals.push_back((n + 1e-9 * RandomUnit(rng)).normalized());
    }
  }
  for (int i = 0; i < 8; ++i) {
    normals.emplace_back(i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0);
    normals.back().normalize();
  }
  for (int i = 0; i < 40; ++i) normals.push_back(RandomUnit(rng));
  return normals;
}

/// Rotation vectors: zero, tiny, random, and angles near pi.
std::vector<Eigen::Vector3d> TestRotationVectors(Rng& rng) {
  std::vector<Eigen::Vector3d> ws = {Eigen::Vector3d::Zero(), 1e-9 * RandomUnit(rng),
                                     1e-5 * RandomUnit(rng)};
  for (int i = 0; i < 20; ++i) ws.push_back(rng.Uniform(0.0, M_PI) * RandomUnit(rng));
  for (double angle : {M_PI - 1e-2, M_PI - 1e-5}) ws.push_back(angle * RandomUnit(rng));
  return ws;
}

// ------------------------------------------------------------------------------------ SO(3)

TEST(So3Test, HatIsCrossProduct) {
  Rng rng(1);
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d a = RandomUnit(rng), b = RandomUnit(rng);
    EXPECT_LT((Hat(a) * b - a.cross(b)).norm(), 1e-15);
  }
}

TEST(So3Test, ExpMatchesAngleAxisAndLogInvertsIt) {
  Rng rng(2);
  for (const Eigen::Vector3d& w : TestRotationVectors(rng)) {
    const double angle = w.norm();
    const Eigen::Matrix3d R_ref = angle > 0.0
                                      ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                      : Eigen::Matrix3d::Identity();
    EXPECT_LT((Exp(w) - R_ref).norm(), 1e-14) << w.transpose();
    EXPECT_LT((Log(Exp(w)) - w).norm(), 1e-9) << w.transpose();
    EXPECT_LT((LogQuaternion(ExpQuaternion(w)) - w).norm(), 1e-12) << w.transpose();
  }
}

TEST(So3Test, LogAtExactlyPiHasAnglePi) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, axis).toRotationMatrix();
  const Eigen::Vector3d w = Log(R);
  EXPECT_NEAR(w.norm(), M_PI, 1e-9);
  EXPECT_NEAR(std::abs(w.normalized().dot(axis)), 1.0, 1e-9);
}

TEST(So3Test, RightJacobianMatchesNumericDerivativeOfExp) {
  Rng rng(3);
  const double h = 1e-6;
  for (const Eigen::Vector3d& w : TestRotationVectors(rng)) {
    const Eigen::Matrix3d R_inv = Exp(w).transpose();
    Eigen::Matrix3d J_num;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
      // Exp(w)^-1 Exp(w + e) = Exp(Jr e).
      J_num.col(k) = (Log(R_inv * Exp(w + e)) - Log(R_inv * Exp(w - e))) / (2.0 * h);
    }
    EXPECT_LT((J_num - RightJacobian(w)).norm(), 1e-7) << w.transpose();
    EXPECT_LT((RightJacobian(w) * RightJacobianInverse(w) - Eigen::Matrix3d::Identity()).norm(),
              1e-9)
        << w.transpose();
    EXPECT_LT((LeftJacobian(w) * LeftJacobianInverse(w) - Eigen::Matrix3d::Identity()).norm(),
              1e-9);
  }
}

TEST(So3Test, JacobianInversesMatchNumericDerivativeOfLog) {
  Rng rng(4);
  const double h = 1e-7;
  for (const Eigen::Vector3d& w : TestRotationVectors(rng)) {
    if (w.norm() > M_PI - 1e-3) continue;  // Log wraps at pi: no derivative across it.
    const Eigen::Matrix3d R = Exp(w);
    Eigen::Matrix3d Jr_num, Jl_num;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
      Jr_num.col(k) = (Log(R * Exp(e)) - Log(R * Exp(-e))) / (2.0 * h);
      Jl_num.col(k) = (Log(Exp(e) * R) - Log(Exp(-e) * R)) / (2.0 * h);
    }
    EXPECT_LT((Jr_num - RightJacobianInverse(w)).norm(), 1e-6) << w.transpose();
    EXPECT_LT((Jl_num - LeftJacobianInverse(w)).norm(), 1e-6) << w.transpose();
  }
}

// ------------------------------------------------------------------------------ TangentBasis

TEST(TangentBasisTest, OrthonormalRightHandedForAllNormals) {
  Rng rng(5);
  for (const Eigen::Vector3d& n : TestNormals(rng)) {
    const Eigen::Matrix<double, 3, 2> B = TangentBasis(n);
    EXPECT_LT((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 1e-14) << n.transpose();
    EXPECT_LT((B.transpose() * n).norm(), 1e-14) << n.transpose();
    EXPECT_NEAR(B.col(0).cross(B.col(1)).dot(n), 1.0, 1e-14) << n.transpose();
    EXPECT_TRUE(B.allFinite());
  }
}

TEST(TangentBasisTest, ContinuousAroundEveryAxisAndHorizontalDirection) {
  // Normals orthogonal to a coordinate axis (walls, floors, ceilings): a tiny change of n gives a
  // tiny change of the basis (no switch nearby), which a "smallest component" rule cannot give
  // at the axes, where two components tie at zero.
  Rng rng(6);
  std::vector<Eigen::Vector3d> normals;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 24; ++i) {
      const double phi = 2.0 * M_PI * i / 24.0;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[(axis + 1) % 3] = std::cos(phi);
      n[(axis + 2) % 3] = std::sin(phi);
      normals.push_back(n);
    }
  }
  for (const Eigen::Vector3d& n : normals) {
    const Eigen::Vector3d n2 = (n + 1e-6 * RandomUnit(rng)).normalized();
    EXPECT_LT((TangentBasis(n2) - TangentBasis(n)).norm(), 1e-5) << n.transpose();
  }
}

// ------------------------------------------------------------------------------ PoseManifold

TEST(PoseManifoldTest, ParamsRoundTrip) {
  Rng rng(7);
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = RandomRotation(rng).toRotationMatrix();
    T.translation() = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    const std::array<double, 7> params = PoseToParams(T);
    EXPECT_LT((ParamsToPose(params.data()).matrix() - T.matrix()).norm(), 1e-14);
    EXPECT_NEAR(Eigen::Vector4d(params[3], params[4], params[5], params[6]).norm(), 1.0, 1e-15);
  }
}

TEST(PoseManifoldTest, PlusIsLeftPerturbationAndKeepsUnitQuaternion) {
  Rng rng(8);
  const PoseManifold manifold;
  for (const Eigen::Vector3d& w : TestRotationVectors(rng)) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Exp(w);
    T.translation() = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    const std::array<double, 7> x = PoseToParams(T);
    std::array<double, 6> delta;
    for (double& v : delta) v = 0.3 * rng.Normal();
    std::array<double, 7> y;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), y.data()));
    const Eigen::Isometry3d T_y = ParamsToPose(y.data());
    const Eigen::Vector3d dt(delta[0], delta[1], delta[2]);
    const Eigen::Vector3d dtheta(delta[3], delta[4], delta[5]);
    EXPECT_LT((T_y.linear() - Exp(dtheta) * T.linear()).norm(), 1e-13);
    EXPECT_LT((T_y.translation() - T.translation() - dt).norm(), 1e-14);
    EXPECT_NEAR(Eigen::Vector4d(y[3], y[4], y[5], y[6]).norm(), 1.0, 1e-15);
  }
}

TEST(PoseManifoldTest, MinusInvertsPlusIncludingNear180Degrees) {
  Rng rng(9);
  const PoseManifold manifold;
  for (const Eigen::Vector3d& w : TestRotationVectors(rng)) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Exp(w);
    const std::array<double, 7> x = PoseToParams(T);
    for (double step_angle : {1e-8, 0.5, 3.0}) {
      std::array<double, 6> delta;
      const Eigen::Vector3d dtheta = step_angle * RandomUnit(rng);
      for (int k = 0; k < 3; ++k) delta[k] = rng.Normal();
      for (int k = 0; k < 3; ++k) delta[3 + k] = dtheta[k];
      std::array<double, 7> y;
      std::array<double, 6> back;
      ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), y.data()));
      ASSERT_TRUE(manifold.Minus(y.data(), x.data(), back.data()));
      for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], delta[k], 1e-10) << k;
      // Plus(x, Minus(y, x)) = y.
      std::array<double, 7> y2;
      ASSERT_TRUE(manifold.Plus(x.data(), back.data(), y2.data()));
      EXPECT_LT((ParamsToPose(y2.data()).matrix() - ParamsToPose(y.data()).matrix()).norm(), 1e-10);
    }
  }
}

TEST(PoseManifoldTest, JacobiansAreIdentityBlocks) {
  const PoseManifold manifold;
  EXPECT_EQ(manifold.AmbientSize(), 7);
  EXPECT_EQ(manifold.TangentSize(), 6);
  const std::array<double, 7> x = {1, 2, 3, 0, 0, 0, 1};
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> minus;
  plus.setConstant(5.0);
  minus.setConstant(5.0);
  ASSERT_TRUE(manifold.PlusJacobian(x.data(), plus.data()));
  ASSERT_TRUE(manifold.MinusJacobian(x.data(), minus.data()));
  Eigen::Matrix<double, 7, 6> expected = Eigen::Matrix<double, 7, 6>::Zero();
  expected.topRows<6>().setIdentity();
  EXPECT_TRUE(Plus76(plus) == expected);
  EXPECT_TRUE(Minus67(minus) == expected.transpose());
}

// ----------------------------------------------------------------------------- PlaneManifold

TEST(PlaneManifoldTest, ParamsRoundTrip) {
  const Plane plane{Eigen::Vector3d(0.0, 0.0, 2.0), -1.5};
  const std::array<double, 4> params = PlaneToParams(plane);
  EXPECT_DOUBLE_EQ(params[2], 1.0);
  EXPECT_DOUBLE_EQ(params[3], -1.5);
  const Plane back = ParamsToPlane(params.data());
  EXPECT_LT((back.normal - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(back.d, -1.5);
}

TEST(PlaneManifoldTest, PlusKeepsUnitNormalAndMovesAlongTheBasis) {
  Rng rng(10);
  const PlaneManifold manifold;
  for (const Eigen::Vector3d& n : TestNormals(rng)) {
    const std::array<double, 4> x = {n.x(), n.y(), n.z(), rng.Normal()};
    const std::array<double, 3> delta = {2.0 * rng.Normal(), 2.0 * rng.Normal(), rng.Normal()};
    std::array<double, 4> y;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), y.data()));
    const Eigen::Vector3d n_y(y[0], y[1], y[2]);
    EXPECT_NEAR(n_y.norm(), 1.0, 1e-15);
    EXPECT_DOUBLE_EQ(y[3], x[3] + delta[2]);
    // The geodesic angle equals |[a b]| (exact exponential, |[a b]| < pi here or wrapped).
    const double step = std::hypot(delta[0], delta[1]);
    const double angle = std::acos(std::clamp(n.dot(n_y), -1.0, 1.0));
    const double wrapped = std::abs(std::remainder(step, 2.0 * M_PI));
    EXPECT_NEAR(angle, wrapped, 1e-7) << n.transpose();
  }
}

TEST(PlaneManifoldTest, MinusInvertsPlusAtAxisNormals) {
  Rng rng(11);
  const PlaneManifold manifold;
  for (const Eigen::Vector3d& n : TestNormals(rng)) {
    for (double step : {1e-9, 0.2, 2.5}) {
      const std::array<double, 4> x = {n.x(), n.y(), n.z(), 0.0};
      const Eigen::Vector2d ab = step * Eigen::Vector2d(rng.Normal(), rng.Normal()).normalized();
      const std::array<double, 3> delta = {ab[0], ab[1], rng.Normal()};
      std::array<double, 4> y;
      std::array<double, 3> back;
      ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), y.data()));
      ASSERT_TRUE(manifold.Minus(y.data(), x.data(), back.data()));
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], delta[k], 1e-9) << n.transpose();
    }
  }
}

TEST(PlaneManifoldTest, JacobiansAreIdentityBlocks) {
  const PlaneManifold manifold;
  EXPECT_EQ(manifold.AmbientSize(), 4);
  EXPECT_EQ(manifold.TangentSize(), 3);
  const std::array<double, 4> x = {0, 0, 1, 2};
  Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
  Eigen::Matrix<double, 3, 4, Eigen::RowMajor> minus;
  ASSERT_TRUE(manifold.PlusJacobian(x.data(), plus.data()));
  ASSERT_TRUE(manifold.MinusJacobian(x.data(), minus.data()));
  Eigen::Matrix<double, 4, 3> expected = Eigen::Matrix<double, 4, 3>::Zero();
  expected.topRows<3>().setIdentity();
  EXPECT_TRUE(Plus43(plus) == expected);
  EXPECT_TRUE(Minus34(minus) == expected.transpose());
}

}  // namespace
}  // namespace strux::slam
