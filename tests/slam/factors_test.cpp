// Tests of strux/slam/factors.hpp: every factor's analytic tangent Jacobian against central
// differences over the manifolds' Plus at many random states and at the hard cases (normals
// along +-x, +-y, +-z, d = 0, poses rotated ~180 degrees, points near the image border); zero
// residual at the true state; and a tiny Ceres problem per factor that recovers a perturbed state.

#include "strux/slam/factors.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/random.hpp"
#include "strux/slam/manifolds.hpp"
#include "strux/slam/so3.hpp"

namespace strux::slam {
namespace {

// ------------------------------------------------------------------------------- fixtures

Eigen::Vector3d RandomUnit(Rng& rng) {
  Eigen::Vector3d v(rng.Normal(), rng.Normal(), rng.Normal());
  while (v.norm() < 1e-6) v = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  return v.normalized();
}

Eigen::Vector3d RandomVector(Rng& rng, double sigma) {
  return sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
}

Eigen::Isometry3d MakePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

Eigen::Isometry3d RandomPose(Rng& rng) {
  return MakePose(Exp(rng.Uniform(0.0, M_PI) * RandomUnit(rng)), RandomVector(rng, 2.0));
}

/// Poses: identity, random, and rotated by ~180 degrees about each axis and random axes.
std::vector<Eigen::Isometry3d> TestPoses(Rng& rng) {
  std::vector<Eigen::Isometry3d> poses = {Eigen::Isometry3d::Identity()};
  for (int axis = 0; axis < 3; ++axis) {
    for (double angle : {M_PI, M_PI - 1e-6, M_PI - 1e-2}) {
      poses.push_back(MakePose(Exp(angle * Eigen::Vector3d::Unit(axis)), RandomVector(rng, 1.0)));
    }
  }
  for (int i = 0; i < 4; ++i) {
    poses.push_back(MakePose(Exp((M_PI - 1e-4) * RandomUnit(rng)), RandomVector(rng, 1.0)));
  }
  for (int i = 0; i < 12; ++i) poses.push_back(RandomPose(rng));
  return poses;
}

/// Unit normals: +-x, +-y, +-z, tiny perturbations of them, diagonals, and random ones.
std::vector<Eigen::Vector3d> TestNormals(Rng& rng) {
  std::vector<Eigen::Vector3d> normals;
  for (int axis = 0; axis < 3; ++axis) {
    for (double s : {1.0, -1.0}) {
      normals.push_back(s * Eigen::Vector3d::Unit(axis));
      normals.push_back((s * Eigen::Vector3d::Unit(axis) + 1e-7 * RandomUnit(rng)).normalized());
    }
  }
  normals.push_back(Eigen::Vector3d::Ones().normalized());
  normals.push_back(-Eigen::Vector3d::Ones().normalized());
  for (int i = 0; i < 10; ++i) normals.push_back(RandomUnit(rng));
  return normals;
}

/// Planes over TestNormals with d = 0 and a random d.
std::vector<Plane> TestPlanes(Rng& rng) {
  std::vector<Plane> planes;
  for (const Eigen::Vector3d& n : TestNormals(rng)) {
    planes.push_back({n, 0.0});
    planes.push_back({n, rng.Uniform(-3.0, 3.0)});
  }
  return planes;
}

template <size_t N>
std::vector<double> ToVector(const std::array<double, N>& a) {
  return std::vector<double>(a.begin(), a.end());
}

std::vector<double> ToVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// ------------------------------------------------------------------------ Jacobian checker

/// One parameter block of a Jacobian check: its value and manifold (nullptr = Euclidean).
struct CheckBlock {
  std::vector<double> x;
  const ceres::Manifold* manifold = nullptr;
};

/// Residuals of `f` at `blocks`; false when Evaluate fails.
bool EvaluateResiduals(const ceres::CostFunction& f, const std::vector<CheckBlock>& blocks,
                       Eigen::VectorXd* residuals) {
  std::vector<const double*> params;
  for (const CheckBlock& b : blocks) params.push_back(b.x.data());
  residuals->resize(f.num_residuals());
  return f.Evaluate(params.data(), residuals->data(), nullptr);
}

/// Largest error of the analytic tangent Jacobian of `f` at `blocks` relative to central
/// differences over Plus(x, +-h e_k), divided by max(1, max |J|) of that block. Also fails (large
/// value) when the non-tangent columns are not zero or Evaluate fails.
double JacobianError(const ceres::CostFunction& f, const std::vector<CheckBlock>& blocks,
                     double h = 1e-6) {
  const int num_residuals = f.num_residuals();
  std::vector<const double*> params;
  std::vector<Eigen::MatrixXd> analytic;  // Column-major copies of the row-major Jacobians.
  std::vector<std::vector<double>> storage(blocks.size());
  std::vector<double*> jac_ptrs;
  for (size_t i = 0; i < blocks.size(); ++i) {
    params.push_back(blocks[i].x.data());
    storage[i].assign(num_residuals * blocks[i].x.size(), 0.0);
    jac_ptrs.push_back(storage[i].data());
  }
  Eigen::VectorXd r0(num_residuals);
  if (!f.Evaluate(params.data(), r0.data(), jac_ptrs.data())) return 1e300;
  double worst = 0.0;
  for (size_t i = 0; i < blocks.size(); ++i) {
    const int ambient = static_cast<int>(blocks[i].x.size());
    const ceres::Manifold* m = blocks[i].manifold;
    const int tangent = m != nullptr ? m->TangentSize() : ambient;
    const Eigen::MatrixXd J =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            storage[i].data(), num_residuals, ambient);
    const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
    if (tangent < ambient) worst = std::max(worst, J.rightCols(ambient - tangent).norm());
    for (int k = 0; k < tangent; ++k) {
      std::vector<CheckBlock> plus = blocks, minus = blocks;
      std::vector<double> delta(tangent, 0.0);
      for (double sign : {1.0, -1.0}) {
        delta[k] = sign * h;
        std::vector<double>& out = sign > 0 ? plus[i].x : minus[i].x;
        if (m != nullptr) {
          m->Plus(blocks[i].x.data(), delta.data(), out.data());
        } else {
          out[k] = blocks[i].x[k] + delta[k];
        }
      }
      Eigen::VectorXd rp, rm;
      if (!EvaluateResiduals(f, plus, &rp) || !EvaluateResiduals(f, minus, &rm)) return 1e300;
      const Eigen::VectorXd numeric = (rp - rm) / (2.0 * h);
      worst = std::max(worst, (numeric - J.col(k)).cwiseAbs().maxCoeff() / scale);
    }
  }
  return worst;
}

const PoseManifold kPoseManifold;
const PlaneManifold kPlaneManifold;

CheckBlock PoseBlock(const Eigen::Isometry3d& T_cw) {
  return {ToVector(PoseToParams(T_cw)), &kPoseManifold};
}
CheckBlock PlaneBlock(const Plane& plane) {
  return {ToVector(PlaneToParams(plane)), &kPlaneManifold};
}
CheckBlock PointBlock(const Eigen::Vector3d& p) { return {ToVector(p), nullptr}; }

constexpr double kJacobianTolerance = 1e-6;

/// A factor whose pose Jacobian is deliberately wrong (rotation columns scaled), to show that the
/// checker catches errors.
class WrongJacobianFactor final : public ceres::SizedCostFunction<3, 7, 3> {
 public:
  explicit WrongJacobianFactor(const RgbdPointFactor& inner) : inner_(inner) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!inner_.Evaluate(parameters, residuals, jacobians)) return false;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int row = 0; row < 3; ++row) jacobians[0][row * 7 + 4] *= 1.01;
    }
    return true;
  }

 private:
  const RgbdPointFactor& inner_;
};

// -------------------------------------------------------------------------- RgbdPointFactor

PinholeCamera TestCamera(bool flipped_y) {
  PinholeCamera camera;
  camera.fx = 481.2;
  camera.fy = flipped_y ? -480.0 : 480.0;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

TEST(RgbdPointFactorTest, CheckerDetectsAWrongJacobian) {
  Rng rng(100);
  const PinholeCamera camera = TestCamera(false);
  const Eigen::Isometry3d T_cw = RandomPose(rng);
  const Eigen::Vector3d p_c(0.3, -0.2, 2.0);
  const RgbdPointFactor factor(camera.Project(p_c), 2.0, camera, 1.0, 0.01);
  const WrongJacobianFactor wrong(factor);
  const std::vector<CheckBlock> blocks = {PoseBlock(T_cw), PointBlock(T_cw.inverse() * p_c)};
  EXPECT_LT(JacobianError(factor, blocks), kJacobianTolerance);
  EXPECT_GT(JacobianError(wrong, blocks), 1e-3);
}

TEST(RgbdPointFactorTest, AnalyticJacobianMatchesNumeric) {
  Rng rng(101);
  int checked = 0;
  for (bool flipped_y : {false, true}) {
    const PinholeCamera camera = TestCamera(flipped_y);
    for (const Eigen::Isometry3d& T_cw : TestPoses(rng)) {
      // Pixels: random, the four corners and border midpoints; depth: none or measured.
      std::vector<Eigen::Vector2d> pixels = {{0.5, 0.5},     {639.5, 0.5}, {0.5, 479.5},
                                             {639.5, 479.5}, {0.0, 240.0}, {320.0, 479.9}};
      for (int i = 0; i < 4; ++i) pixels.emplace_back(rng.Uniform(0, 640), rng.Uniform(0, 480));
      for (const Eigen::Vector2d& px : pixels) {
        const double z = rng.Uniform(0.2, 8.0);
        const Eigen::Vector3d p_w = T_cw.inverse() * camera.Backproject(px.x(), px.y(), z);
        const Eigen::Vector2d uv = px + Eigen::Vector2d(rng.Normal(), rng.Normal());
        for (double depth : {0.0, z + 0.01 * rng.Normal()}) {
          const RgbdPointFactor factor(uv, depth, camera, 1.5, 0.02);
          EXPECT_LT(JacobianError(factor, {PoseBlock(T_cw), PointBlock(p_w)}), kJacobianTolerance)
              << "px " << px.transpose() << " z " << z << " depth " << depth;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(RgbdPointFactorTest, ZeroResidualAtTruthMonocularRowAndBehindCamera) {
  const PinholeCamera camera = TestCamera(true);
  Rng rng(102);
  const Eigen::Isometry3d T_cw = RandomPose(rng);
  const Eigen::Vector3d p_c(-0.4, 0.25, 3.0);
  const Eigen::Vector3d p_w = T_cw.inverse() * p_c;
  const std::array<double, 7> pose = PoseToParams(T_cw);
  const double* params[2] = {pose.data(), p_w.data()};
  double r[3];
  const RgbdPointFactor rgbd(camera.Project(p_c), 3.0, camera, 1.0, 0.01);
  ASSERT_TRUE(rgbd.Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);

  const RgbdPointFactor mono(camera.Project(p_c) + Eigen::Vector2d(2.0, -1.0), 0.0, camera, 2.0,
                             -1.0);  // sigma_depth unused without depth.
  double J0[21], J1[9];
  double* jacobians[2] = {J0, J1};
  ASSERT_TRUE(mono.Evaluate(params, r, jacobians));
  EXPECT_NEAR(r[0], -1.0, 1e-9);  // Predicted minus observed, over sigma_px.
  EXPECT_NEAR(r[1], 0.5, 1e-9);
  EXPECT_EQ(r[2], 0.0);
  for (int c = 0; c < 7; ++c) EXPECT_EQ(J0[14 + c], 0.0);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(J1[6 + c], 0.0);

  const Eigen::Vector3d behind_w = T_cw.inverse() * Eigen::Vector3d(0.0, 0.0, -1.0);
  const double* params_behind[2] = {pose.data(), behind_w.data()};
  EXPECT_FALSE(rgbd.Evaluate(params_behind, r, nullptr));
  EXPECT_THROW(RgbdPointFactor(camera.Project(p_c), 3.0, camera, 0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(RgbdPointFactor(camera.Project(p_c), 3.0, camera, 1.0, 0.0), std::invalid_argument);
}

TEST(RgbdPointFactorTest, CeresRecoversPerturbedPoseFromFixedPoints) {
  Rng rng(103);
  const PinholeCamera camera = TestCamera(false);
  const Eigen::Isometry3d T_true =
      MakePose(Exp((M_PI - 0.05) * RandomUnit(rng)), RandomVector(rng, 1.0));
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d p_c =
        camera.Backproject(rng.Uniform(0, 640), rng.Uniform(0, 480), rng.Uniform(1.0, 5.0));
    points.push_back(T_true.inverse() * p_c);
  }
  std::array<double, 7> pose =
      PoseToParams(MakePose(Exp(Eigen::Vector3d(0.05, -0.04, 0.03)) * T_true.linear(),
                            T_true.translation() + Eigen::Vector3d(0.05, 0.03, -0.04)));
  ceres::Problem problem;
  problem.AddParameterBlock(pose.data(), 7, new PoseManifold);
  for (Eigen::Vector3d& p : points) {
    const Eigen::Vector3d p_c = T_true * p;
    problem.AddResidualBlock(new RgbdPointFactor(camera.Project(p_c), p_c.z(), camera, 1.0, 0.01),
                             nullptr, pose.data(), p.data());
    problem.SetParameterBlockConstant(p.data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Eigen::Isometry3d T_est = ParamsToPose(pose.data());
  EXPECT_LT((T_est.translation() - T_true.translation()).norm(), 1e-6);
  EXPECT_LT(Log(T_est.linear() * T_true.linear().transpose()).norm(), 1e-6);
}

TEST(RgbdPointFactorTest, CeresRecoversPerturbedPointFromTwoFixedPoses) {
  Rng rng(104);
  const PinholeCamera camera = TestCamera(true);
  const Eigen::Vector3d p_true(0.5, -0.3, 4.0);
  Eigen::Vector3d p = p_true + Eigen::Vector3d(0.2, -0.1, 0.3);
  std::vector<std::array<double, 7>> poses;
  for (int i = 0; i < 2; ++i) {
    poses.push_back(PoseToParams(MakePose(Exp(0.1 * RandomUnit(rng)), RandomVector(rng, 0.3))));
  }
  ceres::Problem problem;
  for (std::array<double, 7>& pose : poses) {
    const Eigen::Vector3d p_c = ParamsToPose(pose.data()) * p_true;
    problem.AddResidualBlock(new RgbdPointFactor(camera.Project(p_c), 0.0, camera, 1.0, 0.01),
                             nullptr, pose.data(), p.data());
    problem.SetManifold(pose.data(), new PoseManifold);
    problem.SetParameterBlockConstant(pose.data());
  }
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_LT((p - p_true).norm(), 1e-6) << summary.BriefReport();
}

// ------------------------------------------------------------------- PlaneObservationFactor

TEST(PlaneObservationFactorTest, AnalyticJacobianMatchesNumeric) {
  Rng rng(200);
  int checked = 0;
  const Eigen::Matrix3d S = PlaneSqrtInformation(0.02, 0.01);
  Eigen::Matrix3d S_full = S;
  S_full(0, 1) = 3.0;
  S_full(0, 2) = -7.0;
  S_full(1, 2) = 2.0;
  for (const Eigen::Isometry3d& T_cw : TestPoses(rng)) {
    for (const Plane& plane_w : TestPlanes(rng)) {
      // Observation: the true camera-frame plane, slightly perturbed (not at the optimum).
      Plane obs = plane_w.Transformed(T_cw);
      obs.normal = (obs.normal + 0.02 * RandomUnit(rng)).normalized();
      obs.d += 0.01 * rng.Normal();
      for (const Eigen::Matrix3d& sqrt_info : {S, S_full}) {
        const PlaneObservationFactor factor(obs, sqrt_info);
        EXPECT_LT(JacobianError(factor, {PoseBlock(T_cw), PlaneBlock(plane_w)}), kJacobianTolerance)
            << "n_w " << plane_w.normal.transpose() << " d " << plane_w.d;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(PlaneObservationFactorTest, ZeroResidualAtTruth) {
  Rng rng(201);
  for (const Eigen::Isometry3d& T_cw : TestPoses(rng)) {
    for (const Plane& plane_w : TestPlanes(rng)) {
      const PlaneObservationFactor factor(plane_w.Transformed(T_cw),
                                          PlaneSqrtInformation(0.01, 0.01));
      const std::array<double, 7> pose = PoseToParams(T_cw);
      const std::array<double, 4> plane = PlaneToParams(plane_w);
      const double* params[2] = {pose.data(), plane.data()};
      double r[3];
      ASSERT_TRUE(factor.Evaluate(params, r, nullptr));
      for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);
    }
  }
  EXPECT_THROW(PlaneSqrtInformation(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(PlaneSqrtInformation(1.0, -1.0), std::invalid_argument);
}

TEST(PlaneObservationFactorTest, CeresRecoversPlaneFromFixedPosesAndPoseFromThreePlanes) {
  Rng rng(202);
  const Plane floor_w{Eigen::Vector3d::UnitZ(), 0.0};  // z = 0, normal up.
  const Plane wall_x{Eigen::Vector3d::UnitX(), 2.0};   // x = -2, normal +x.
  const Plane wall_y{-Eigen::Vector3d::UnitY(), 3.0};  // y = 3, normal -y.
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 3; ++i) {
    poses.push_back(
        MakePose(Exp((M_PI / 2 + 0.2 * i) * Eigen::Vector3d::UnitX()), RandomVector(rng, 0.5)));
  }
  // 1) Plane free, poses fixed.
  std::array<double, 4> plane = PlaneToParams({Eigen::Vector3d(0.1, -0.1, 1.0), 0.2});
  std::vector<std::array<double, 7>> pose_params;
  for (const auto& T : poses) pose_params.push_back(PoseToParams(T));
  ceres::Problem problem;
  problem.AddParameterBlock(plane.data(), 4, new PlaneManifold);
  for (size_t i = 0; i < poses.size(); ++i) {
    problem.AddResidualBlock(
        new PlaneObservationFactor(floor_w.Transformed(poses[i]), PlaneSqrtInformation(0.01, 0.01)),
        nullptr, pose_params[i].data(), plane.data());
    problem.SetManifold(pose_params[i].data(), new PoseManifold);
    problem.SetParameterBlockConstant(pose_params[i].data());
  }
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Plane est = ParamsToPlane(plane.data());
  EXPECT_LT((est.normal - floor_w.normal).norm(), 1e-7) << summary.BriefReport();
  EXPECT_NEAR(est.d, floor_w.d, 1e-7);

  // 2) Pose free, three orthogonal planes fixed.
  std::array<double, 7> pose =
      PoseToParams(MakePose(Exp(Eigen::Vector3d(0.05, 0.05, -0.05)) * poses[0].linear(),
                            poses[0].translation() + Eigen::Vector3d(0.1, -0.1, 0.05)));
  std::vector<std::array<double, 4>> planes = {PlaneToParams(floor_w), PlaneToParams(wall_x),
                                               PlaneToParams(wall_y)};
  ceres::Problem problem2;
  problem2.AddParameterBlock(pose.data(), 7, new PoseManifold);
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane obs = ParamsToPlane(planes[i].data()).Transformed(poses[0]);
    problem2.AddResidualBlock(new PlaneObservationFactor(obs, PlaneSqrtInformation(0.01, 0.01)),
                              nullptr, pose.data(), planes[i].data());
    problem2.SetManifold(planes[i].data(), new PlaneManifold);
    problem2.SetParameterBlockConstant(planes[i].data());
  }
  ceres::Solve(options, &problem2, &summary);
  const Eigen::Isometry3d T_est = ParamsToPose(pose.data());
  EXPECT_LT((T_est.translation() - poses[0].translation()).norm(), 1e-7) << summary.BriefReport();
  EXPECT_LT(Log(T_est.linear() * poses[0].linear().transpose()).norm(), 1e-7);
}

// ---------------------------------------------------------------------- PointOnPlaneFactor

TEST(PointOnPlaneFactorTest, AnalyticJacobianMatchesNumericAndZeroOnPlane) {
  Rng rng(300);
  const PointOnPlaneFactor factor(0.01);
  int checked = 0;
  for (const Plane& plane : TestPlanes(rng)) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d p = RandomVector(rng, 3.0);
      EXPECT_LT(JacobianError(factor, {PointBlock(p), PlaneBlock(plane)}), kJacobianTolerance);
      ++checked;
    }
    // On the plane: zero residual.
    const Eigen::Vector3d on = RandomVector(rng, 3.0);
    const Eigen::Vector3d p_on = on - plane.SignedDistance(on) * plane.normal;
    const std::array<double, 4> pl = PlaneToParams(plane);
    const double* params[2] = {p_on.data(), pl.data()};
    double r;
    ASSERT_TRUE(factor.Evaluate(params, &r, nullptr));
    EXPECT_NEAR(r, 0.0, 1e-9);
  }
  EXPECT_GT(checked, 100);
}

TEST(PointOnPlaneFactorTest, CeresRecoversPlaneFromFixedPoints) {
  Rng rng(301);
  const Plane truth{Eigen::Vector3d(0.0, -1.0, 0.0), 1.2};  // Floor y = 1.2 in a y-down frame.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d q(rng.Uniform(-2, 2), 0.0, rng.Uniform(-2, 2));
    points.push_back(q - truth.SignedDistance(q) * truth.normal);
  }
  std::array<double, 4> plane = PlaneToParams({Eigen::Vector3d(0.1, -1.0, -0.1), 1.0});
  ceres::Problem problem;
  problem.AddParameterBlock(plane.data(), 4, new PlaneManifold);
  for (Eigen::Vector3d& p : points) {
    problem.AddResidualBlock(new PointOnPlaneFactor(0.01), nullptr, p.data(), plane.data());
    problem.SetParameterBlockConstant(p.data());
  }
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Plane est = ParamsToPlane(plane.data());
  EXPECT_LT((est.normal - truth.normal).norm(), 1e-7) << summary.BriefReport();
  EXPECT_NEAR(est.d, truth.d, 1e-7);
}

// ------------------------------------------------------ PlaneNormalPrior, HorizontalNormal

TEST(PlaneNormalPriorFactorTest, AnalyticJacobianMatchesNumeric) {
  Rng rng(400);
  for (const Eigen::Vector3d& direction : TestNormals(rng)) {
    const PlaneNormalPriorFactor prior(direction, 0.01);
    const HorizontalNormalFactor horizontal(direction, 0.02);
    for (const Plane& plane : TestPlanes(rng)) {
      EXPECT_LT(JacobianError(prior, {PlaneBlock(plane)}), kJacobianTolerance);
      EXPECT_LT(JacobianError(horizontal, {PlaneBlock(plane)}), kJacobianTolerance);
    }
  }
}

TEST(PlaneNormalPriorFactorTest, CeresLevelsATiltedFloorAndVerticalisesAWall) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::array<double, 4> floor = PlaneToParams({Eigen::Vector3d(0.05, -0.03, 1.0), 0.1});
  std::array<double, 4> wall = PlaneToParams({Eigen::Vector3d(1.0, 0.2, 0.1), -2.0});
  ceres::Problem problem;
  problem.AddParameterBlock(floor.data(), 4, new PlaneManifold);
  problem.AddParameterBlock(wall.data(), 4, new PlaneManifold);
  problem.AddResidualBlock(new PlaneNormalPriorFactor(up, 0.01), nullptr, floor.data());
  problem.AddResidualBlock(new HorizontalNormalFactor(up, 0.01), nullptr, wall.data());
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_LT((ParamsToPlane(floor.data()).normal - up).norm(), 1e-7) << summary.BriefReport();
  EXPECT_NEAR(ParamsToPlane(wall.data()).normal.dot(up), 0.0, 1e-7);
  EXPECT_DOUBLE_EQ(floor[3], 0.1);  // The prior does not touch d.
  // Zero residual at the true state.
  const std::array<double, 4> level = PlaneToParams({up, 0.1});
  const double* params[1] = {level.data()};
  double r[2];
  ASSERT_TRUE(PlaneNormalPriorFactor(up, 0.01).Evaluate(params, r, nullptr));
  EXPECT_NEAR(std::hypot(r[0], r[1]), 0.0, 1e-12);
}

// ---------------------------------------------------------- Perpendicular, Parallel planes

TEST(PlanePairFactorsTest, AnalyticJacobiansMatchNumeric) {
  Rng rng(500);
  const PerpendicularPlanesFactor perpendicular(0.01);
  const ParallelPlanesFactor parallel(false, 0.02);
  const ParallelPlanesFactor opposite(true, 0.02);
  const std::vector<Plane> planes = TestPlanes(rng);
  for (size_t i = 0; i < planes.size(); ++i) {
    for (size_t j = 0; j < planes.size(); j += 3) {
      const std::vector<CheckBlock> blocks = {PlaneBlock(planes[i]), PlaneBlock(planes[j])};
      EXPECT_LT(JacobianError(perpendicular, blocks), kJacobianTolerance);
      EXPECT_LT(JacobianError(parallel, blocks), kJacobianTolerance);
      EXPECT_LT(JacobianError(opposite, blocks), kJacobianTolerance);
    }
  }
}

TEST(PlanePairFactorsTest, CeresMakesWallsPerpendicularAndOpposite) {
  const Plane wall_a{Eigen::Vector3d::UnitX(), 2.0};
  std::array<double, 4> a = PlaneToParams(wall_a);
  std::array<double, 4> perp = PlaneToParams({Eigen::Vector3d(0.1, 1.0, 0.0), 1.0});
  std::array<double, 4> facing = PlaneToParams({Eigen::Vector3d(-1.0, 0.1, -0.05), 3.0});
  ceres::Problem problem;
  for (double* block : {a.data(), perp.data(), facing.data()}) {
    problem.AddParameterBlock(block, 4, new PlaneManifold);
  }
  problem.SetParameterBlockConstant(a.data());
  problem.AddResidualBlock(new PerpendicularPlanesFactor(0.01), nullptr, a.data(), perp.data());
  problem.AddResidualBlock(new ParallelPlanesFactor(true, 0.01), nullptr, a.data(), facing.data());
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_NEAR(ParamsToPlane(perp.data()).normal.dot(wall_a.normal), 0.0, 1e-7);
  EXPECT_LT((ParamsToPlane(facing.data()).normal + wall_a.normal).norm(), 1e-7)
      << summary.BriefReport();
  // Zero residuals at the true relation.
  const double* params[2] = {a.data(), facing.data()};
  double r[3];
  ASSERT_TRUE(ParallelPlanesFactor(true, 0.01).Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-6);
}

// --------------------------------------------------------------------------- RoomCentre

TEST(RoomCentreFactorTest, AnalyticJacobianMatchesNumeric) {
  Rng rng(600);
  const RoomCentreFactor factor(0.05);
  const std::vector<Plane> planes = TestPlanes(rng);
  for (size_t i = 0; i < planes.size(); ++i) {
    const size_t j = (i * 7 + 3) % planes.size();
    const Eigen::Vector3d c = RandomVector(rng, 3.0);
    EXPECT_LT(JacobianError(factor, {PointBlock(c), PlaneBlock(planes[i]), PlaneBlock(planes[j])}),
              kJacobianTolerance);
  }
}

TEST(RoomCentreFactorTest, CeresCentresBetweenFacingWalls) {
  // Walls x = -1 (normal +x) and x = 3 (normal -x): centre at x = 1.
  std::array<double, 4> a = PlaneToParams({Eigen::Vector3d::UnitX(), 1.0});
  std::array<double, 4> b = PlaneToParams({-Eigen::Vector3d::UnitX(), 3.0});
  Eigen::Vector3d c(2.5, 0.7, 1.3);
  ceres::Problem problem;
  problem.AddParameterBlock(a.data(), 4, new PlaneManifold);
  problem.AddParameterBlock(b.data(), 4, new PlaneManifold);
  problem.SetParameterBlockConstant(a.data());
  problem.SetParameterBlockConstant(b.data());
  problem.AddResidualBlock(new RoomCentreFactor(0.05), nullptr, c.data(), a.data(), b.data());
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_NEAR(c.x(), 1.0, 1e-7) << summary.BriefReport();
  EXPECT_NEAR(c.y(), 0.7, 1e-9);  // Minimum-norm step leaves the free directions alone.
}

// ------------------------------------------------------------------------- RelativePose

Eigen::Matrix<double, 6, 6> TestSqrtInformation(Rng& rng, bool full) {
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 6; ++i) S(i, i) = i < 3 ? 100.0 : 50.0;
  if (full) {
    for (int i = 0; i < 6; ++i) {
      for (int j = i + 1; j < 6; ++j) S(i, j) = 10.0 * rng.Normal();
    }
  }
  return S;
}

TEST(RelativePoseFactorTest, AnalyticJacobianMatchesNumeric) {
  Rng rng(700);
  const std::vector<Eigen::Isometry3d> poses = TestPoses(rng);
  int checked = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    for (size_t j = 0; j < poses.size(); j += 2) {
      const Eigen::Isometry3d T_ab_true = poses[i] * poses[j].inverse();
      // Measurements: exact, slightly off, and off by ~170 degrees (E near pi, not at it).
      for (double angle : {0.0, 0.1, M_PI - 0.2}) {
        const Eigen::Isometry3d T_ab_meas =
            T_ab_true * MakePose(Exp(angle * RandomUnit(rng)), RandomVector(rng, 0.2));
        const RelativePoseFactor factor(T_ab_meas, TestSqrtInformation(rng, j % 4 == 0));
        EXPECT_LT(JacobianError(factor, {PoseBlock(poses[i]), PoseBlock(poses[j])}),
                  kJacobianTolerance)
            << "i " << i << " j " << j << " angle " << angle;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(RelativePoseFactorTest, ZeroResidualAtTruthAndCeresRecoversPoseB) {
  Rng rng(701);
  const Eigen::Isometry3d T_a =
      MakePose(Exp((M_PI - 0.01) * RandomUnit(rng)), RandomVector(rng, 1));
  const Eigen::Isometry3d T_b = RandomPose(rng);
  const Eigen::Isometry3d T_ab = T_a * T_b.inverse();
  const Eigen::Matrix<double, 6, 6> S = TestSqrtInformation(rng, true);
  std::array<double, 7> a = PoseToParams(T_a);
  std::array<double, 7> b = PoseToParams(T_b);
  const RelativePoseFactor factor(T_ab, S);
  const double* params[2] = {a.data(), b.data()};
  double r[6];
  ASSERT_TRUE(factor.Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-8);

  b = PoseToParams(MakePose(Exp(Eigen::Vector3d(0.3, -0.2, 0.25)) * T_b.linear(),
                            T_b.translation() + Eigen::Vector3d(0.3, 0.2, -0.1)));
  ceres::Problem problem;
  problem.AddParameterBlock(a.data(), 7, new PoseManifold);
  problem.AddParameterBlock(b.data(), 7, new PoseManifold);
  problem.SetParameterBlockConstant(a.data());
  problem.AddResidualBlock(new RelativePoseFactor(T_ab, S), nullptr, a.data(), b.data());
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Eigen::Isometry3d T_b_est = ParamsToPose(b.data());
  EXPECT_LT((T_b_est.translation() - T_b.translation()).norm(), 1e-7) << summary.BriefReport();
  EXPECT_LT(Log(T_b_est.linear() * T_b.linear().transpose()).norm(), 1e-7);
}

}  // namespace
}  // namespace strux::slam
