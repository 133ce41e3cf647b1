#include "strux/slam/optimizer.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "strux/slam/factors.hpp"
#include "strux/slam/manifolds.hpp"

namespace strux::slam {
namespace {

// ------------------------------------------------------------------------------ validation

/// A field name, formatted only when a check fails: "BaProblem.<vector>[<index>].<member>", or
/// `name` alone when `vector` is null.
struct FieldName {
  const char* vector = nullptr;
  size_t index = 0;
  const char* member = "";
  std::string str() const {
    if (vector == nullptr) return member;
    return std::string("BaProblem.") + vector + "[" + std::to_string(index) + "]." + member;
  }
};

FieldName Field(const char* vector, size_t i, const char* member) { return {vector, i, member}; }
FieldName Field(const char* name) { return {nullptr, 0, name}; }

[[noreturn]] void Fail(const FieldName& field, const std::string& what) {
  throw std::invalid_argument(field.str() + ": " + what);
}

void RequirePositive(double value, const FieldName& field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    Fail(field, "must be finite and > 0, got " + std::to_string(value));
  }
}

void RequireNonZero(const Eigen::Vector3d& v, const FieldName& field) {
  if (!v.allFinite() || !(v.norm() > 1e-12)) Fail(field, "must be a finite non-zero vector");
}

/// Set of ids; throws naming `field` on a repeat.
template <class T>
std::unordered_set<int> UniqueIds(const std::vector<T>& items, const char* vector) {
  std::unordered_set<int> ids;
  ids.reserve(items.size());
  for (size_t i = 0; i < items.size(); ++i) {
    if (!ids.insert(items[i].id).second) {
      Fail(Field(vector, i, "id"), "repeated id " + std::to_string(items[i].id));
    }
  }
  return ids;
}

void RequireKnown(const std::unordered_set<int>& ids, int id, const FieldName& field) {
  if (ids.count(id) == 0) Fail(field, "unknown id " + std::to_string(id));
}

/// Point ids (repeats allowed when identical).
std::unordered_set<int> PointIds(const std::vector<BaPoint>& points) {
  std::unordered_map<int, size_t> first;
  first.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].p_world.allFinite()) Fail(Field("points", i, "p_world"), "not finite");
    const auto [it, inserted] = first.emplace(points[i].id, i);
    const BaPoint& seen = points[it->second];
    if (!inserted && (seen.p_world != points[i].p_world || seen.fixed != points[i].fixed)) {
      Fail(Field("points", i, "id"),
           "repeated id " + std::to_string(points[i].id) + " with a different p_world or fixed");
    }
  }
  std::unordered_set<int> ids;
  ids.reserve(first.size());
  for (const auto& entry : first) ids.insert(entry.first);
  return ids;
}

void ValidateObservations(const BaProblem& p, const std::unordered_set<int>& poses,
                          const std::unordered_set<int>& points) {
  for (size_t i = 0; i < p.observations.size(); ++i) {
    const BaPointObservation& o = p.observations[i];
    RequireKnown(poses, o.pose_id, Field("observations", i, "pose_id"));
    RequireKnown(points, o.point_id, Field("observations", i, "point_id"));
    if (!o.uv.allFinite() || !std::isfinite(o.depth_m)) {
      Fail(Field("observations", i, "uv"), "uv and depth_m must be finite");
    }
    RequirePositive(o.sigma_px, Field("observations", i, "sigma_px"));
    if (o.depth_m > 0.0)
      RequirePositive(o.sigma_depth_m, Field("observations", i, "sigma_depth_m"));
  }
}

void ValidatePlaneTerms(const BaProblem& p, const std::unordered_set<int>& poses,
                        const std::unordered_set<int>& points,
                        const std::unordered_set<int>& planes) {
  for (size_t i = 0; i < p.planes.size(); ++i) {
    RequireNonZero(p.planes[i].plane_world.normal, Field("planes", i, "plane_world.normal"));
  }
  for (size_t i = 0; i < p.plane_observations.size(); ++i) {
    const BaPlaneObservation& o = p.plane_observations[i];
    RequireKnown(poses, o.pose_id, Field("plane_observations", i, "pose_id"));
    RequireKnown(planes, o.plane_id, Field("plane_observations", i, "plane_id"));
    RequireNonZero(o.plane_cam.normal, Field("plane_observations", i, "plane_cam.normal"));
    RequirePositive(o.sigma_normal_rad, Field("plane_observations", i, "sigma_normal_rad"));
    RequirePositive(o.sigma_offset_m, Field("plane_observations", i, "sigma_offset_m"));
  }
  for (size_t i = 0; i < p.points_on_planes.size(); ++i) {
    const BaPointOnPlane& m = p.points_on_planes[i];
    RequireKnown(points, m.point_id, Field("points_on_planes", i, "point_id"));
    RequireKnown(planes, m.plane_id, Field("points_on_planes", i, "plane_id"));
    RequirePositive(m.sigma_m, Field("points_on_planes", i, "sigma_m"));
  }
}

bool IsPairwise(BaPlanePrior::Kind kind) {
  return kind == BaPlanePrior::Kind::kPerpendicular || kind == BaPlanePrior::Kind::kParallel ||
         kind == BaPlanePrior::Kind::kOpposite;
}

void ValidatePriorsRoomsEdges(const BaProblem& p, const std::unordered_set<int>& poses,
                              const std::unordered_set<int>& planes) {
  for (size_t i = 0; i < p.priors.size(); ++i) {
    const BaPlanePrior& prior = p.priors[i];
    RequireKnown(planes, prior.plane_a, Field("priors", i, "plane_a"));
    if (IsPairwise(prior.kind)) {
      RequireKnown(planes, prior.plane_b, Field("priors", i, "plane_b"));
      if (prior.plane_b == prior.plane_a) Fail(Field("priors", i, "plane_b"), "equals plane_a");
    } else {
      RequireNonZero(prior.direction_world, Field("priors", i, "direction_world"));
    }
    RequirePositive(prior.sigma_rad, Field("priors", i, "sigma_rad"));
  }
  UniqueIds(p.rooms, "rooms");
  for (size_t i = 0; i < p.rooms.size(); ++i) {
    const BaRoom& room = p.rooms[i];
    if (!room.centre_world.allFinite()) Fail(Field("rooms", i, "centre_world"), "not finite");
    for (const auto& [a, b] : room.facing_walls) {
      RequireKnown(planes, a, Field("rooms", i, "facing_walls"));
      RequireKnown(planes, b, Field("rooms", i, "facing_walls"));
      if (a == b) Fail(Field("rooms", i, "facing_walls"), "a wall paired with itself");
    }
    RequirePositive(room.sigma_m, Field("rooms", i, "sigma_m"));
  }
  for (size_t i = 0; i < p.relative_poses.size(); ++i) {
    const BaRelativePose& e = p.relative_poses[i];
    RequireKnown(poses, e.pose_a, Field("relative_poses", i, "pose_a"));
    RequireKnown(poses, e.pose_b, Field("relative_poses", i, "pose_b"));
    if (e.pose_a == e.pose_b) Fail(Field("relative_poses", i, "pose_b"), "equals pose_a");
    if (!e.sqrt_information.allFinite() || !e.T_a_b.matrix().allFinite()) {
      Fail(Field("relative_poses", i, "sqrt_information"), "T_a_b and it must be finite");
    }
  }
}

// ----------------------------------------------------------------------- optimisation state

/// The Ceres parameter blocks of one solve and the id -> block index maps.
struct BaState {
  std::vector<std::array<double, kPoseParams>> poses;
  std::vector<bool> pose_fixed;
  std::vector<std::array<double, 3>> points;  // One per distinct point id.
  std::vector<bool> point_fixed;
  std::vector<std::array<double, kPlaneParams>> planes;
  std::vector<bool> plane_fixed;
  std::vector<std::array<double, 3>> rooms;
  std::unordered_map<int, int> pose_index, point_index, plane_index;

  double* Pose(int id) { return poses[static_cast<size_t>(pose_index.at(id))].data(); }
  double* Point(int id) { return points[static_cast<size_t>(point_index.at(id))].data(); }
  double* PlaneBlock(int id) { return planes[static_cast<size_t>(plane_index.at(id))].data(); }
};

BaState InitState(const BaProblem& problem) {
  BaState s;
  s.pose_index.reserve(problem.poses.size());
  s.point_index.reserve(problem.points.size());
  s.plane_index.reserve(problem.planes.size());
  for (const BaPose& p : problem.poses) {
    s.pose_index.emplace(p.id, static_cast<int>(s.poses.size()));
    s.poses.push_back(PoseToParams(p.T_camera_world));
    s.pose_fixed.push_back(p.fixed);
  }
  for (const BaPoint& p : problem.points) {
    if (!s.point_index.emplace(p.id, static_cast<int>(s.points.size())).second) continue;
    s.points.push_back({p.p_world.x(), p.p_world.y(), p.p_world.z()});
    s.point_fixed.push_back(p.fixed);
  }
  for (const BaPlane& p : problem.planes) {
    s.plane_index.emplace(p.id, static_cast<int>(s.planes.size()));
    s.planes.push_back(PlaneToParams(p.plane_world));
    s.plane_fixed.push_back(p.fixed);
  }
  for (const BaRoom& r : problem.rooms) {
    s.rooms.push_back({r.centre_world.x(), r.centre_world.y(), r.centre_world.z()});
  }
  return s;
}

/// Robust kernels of one solve (not owned by the Ceres problems).
struct Losses {
  explicit Losses(const BaConfig& c)
      : rgbd(std::make_unique<ceres::HuberLoss>(c.huber_delta_rgbd)),
        mono(std::make_unique<ceres::HuberLoss>(c.huber_delta_mono)),
        plane(c.huber_delta_plane > 0 ? std::make_unique<ceres::HuberLoss>(c.huber_delta_plane)
                                      : nullptr),
        point_on_plane(c.huber_delta_point_on_plane > 0
                           ? std::make_unique<ceres::HuberLoss>(c.huber_delta_point_on_plane)
                           : nullptr) {}
  std::unique_ptr<ceres::LossFunction> rgbd, mono, plane, point_on_plane;
};

/// One residual block, built once and added to the Ceres problem of every robust pass.
struct ResidualSpec {
  std::unique_ptr<ceres::CostFunction> cost;
  ceres::LossFunction* loss = nullptr;  ///< Not owned; nullptr = plain least squares.
  std::vector<double*> blocks;
  int observation = -1;  ///< Index into BaProblem::observations, -1 for other residuals.
};

void Push(std::vector<ResidualSpec>* specs, ceres::CostFunction* cost, ceres::LossFunction* loss,
          std::vector<double*> blocks, int observation = -1) {
  specs->push_back(
      {std::unique_ptr<ceres::CostFunction>(cost), loss, std::move(blocks), observation});
}

// -------------------------------------------------------------------------- residual terms

/// RgbdPointFactor of a fixed point with the point baked in: the residual has the pose as its
/// only parameter block, so motion-only problems carry no constant point blocks through Ceres'
/// preprocessing (the bulk of its per-solve overhead for a few hundred observations).
class FixedPointRgbdFactor final : public ceres::SizedCostFunction<3, kPoseParams> {
 public:
  FixedPointRgbdFactor(std::unique_ptr<RgbdPointFactor> factor, const double* p_world)
      : factor_(std::move(factor)), p_world_{p_world[0], p_world[1], p_world[2]} {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* blocks[2] = {parameters[0], p_world_.data()};
    double* point_jacobians[2] = {jacobians != nullptr ? jacobians[0] : nullptr, nullptr};
    return factor_->Evaluate(blocks, residuals, jacobians != nullptr ? point_jacobians : nullptr);
  }

 private:
  std::unique_ptr<RgbdPointFactor> factor_;
  std::array<double, 3> p_world_;
};

void AddPointResiduals(const BaProblem& p, const Losses& losses, BaState* s,
                       std::vector<ResidualSpec>* specs) {
  for (size_t i = 0; i < p.observations.size(); ++i) {
    const BaPointObservation& o = p.observations[i];
    const bool has_depth = o.depth_m > 0.0;
    auto factor = std::make_unique<RgbdPointFactor>(o.uv, o.depth_m, p.camera, o.sigma_px,
                                                    has_depth ? o.sigma_depth_m : 1.0);
    ceres::LossFunction* loss = has_depth ? losses.rgbd.get() : losses.mono.get();
    const int point = s->point_index.at(o.point_id);
    double* point_block = s->points[static_cast<size_t>(point)].data();
    if (s->point_fixed[static_cast<size_t>(point)]) {
      Push(specs, new FixedPointRgbdFactor(std::move(factor), point_block), loss,
           {s->Pose(o.pose_id)}, static_cast<int>(i));
    } else {
      Push(specs, factor.release(), loss, {s->Pose(o.pose_id), point_block}, static_cast<int>(i));
    }
  }
}

void AddPlaneResiduals(const BaProblem& p, const BaConfig& config, const Losses& losses, BaState* s,
                       std::vector<ResidualSpec>* specs) {
  if (config.use_plane_observations) {
    for (const BaPlaneObservation& o : p.plane_observations) {
      Push(specs,
           new PlaneObservationFactor(o.plane_cam,
                                      PlaneSqrtInformation(o.sigma_normal_rad, o.sigma_offset_m)),
           losses.plane.get(), {s->Pose(o.pose_id), s->PlaneBlock(o.plane_id)});
    }
  }
  if (config.use_points_on_planes) {
    for (const BaPointOnPlane& m : p.points_on_planes) {
      Push(specs, new PointOnPlaneFactor(m.sigma_m), losses.point_on_plane.get(),
           {s->Point(m.point_id), s->PlaneBlock(m.plane_id)});
    }
  }
}

void AddPriors(const BaProblem& p, BaState* s, std::vector<ResidualSpec>* specs) {
  using Kind = BaPlanePrior::Kind;
  for (const BaPlanePrior& prior : p.priors) {
    double* a = s->PlaneBlock(prior.plane_a);
    switch (prior.kind) {
      case Kind::kNormalAlong:
        Push(specs, new PlaneNormalPriorFactor(prior.direction_world, prior.sigma_rad), nullptr,
             {a});
        break;
      case Kind::kHorizontalNormal:
        Push(specs, new HorizontalNormalFactor(prior.direction_world, prior.sigma_rad), nullptr,
             {a});
        break;
      case Kind::kPerpendicular:
        Push(specs, new PerpendicularPlanesFactor(prior.sigma_rad), nullptr,
             {a, s->PlaneBlock(prior.plane_b)});
        break;
      case Kind::kParallel:
      case Kind::kOpposite:
        Push(specs, new ParallelPlanesFactor(prior.kind == Kind::kOpposite, prior.sigma_rad),
             nullptr, {a, s->PlaneBlock(prior.plane_b)});
        break;
    }
  }
}

void AddRoomResiduals(const BaProblem& p, BaState* s, std::vector<ResidualSpec>* specs) {
  for (size_t r = 0; r < p.rooms.size(); ++r) {
    for (const auto& [a, b] : p.rooms[r].facing_walls) {
      Push(specs, new RoomCentreFactor(p.rooms[r].sigma_m), nullptr,
           {s->rooms[r].data(), s->PlaneBlock(a), s->PlaneBlock(b)});
    }
  }
}

void AddRelativePoseResiduals(const BaProblem& p, BaState* s, std::vector<ResidualSpec>* specs) {
  for (const BaRelativePose& e : p.relative_poses) {
    Push(specs, new RelativePoseFactor(e.T_a_b, e.sqrt_information), nullptr,
         {s->Pose(e.pose_a), s->Pose(e.pose_b)});
  }
}

// --------------------------------------------------------------------------------- solving

/// Manifolds (for every pose and plane block in `cp`) and constancy of the fixed blocks.
void SetUpBlocks(BaState* s, PoseManifold* pose_manifold, PlaneManifold* plane_manifold,
                 ceres::Problem* cp) {
  for (size_t i = 0; i < s->poses.size(); ++i) {
    double* block = s->poses[i].data();
    if (!cp->HasParameterBlock(block)) continue;
    cp->SetManifold(block, pose_manifold);
    if (s->pose_fixed[i]) cp->SetParameterBlockConstant(block);
  }
  for (size_t i = 0; i < s->planes.size(); ++i) {
    double* block = s->planes[i].data();
    if (!cp->HasParameterBlock(block)) continue;
    cp->SetManifold(block, plane_manifold);
    if (s->plane_fixed[i]) cp->SetParameterBlockConstant(block);
  }
  for (size_t i = 0; i < s->points.size(); ++i) {
    double* block = s->points[i].data();
    if (s->point_fixed[i] && cp->HasParameterBlock(block)) cp->SetParameterBlockConstant(block);
  }
}

bool SparseAvailable(ceres::SparseLinearAlgebraLibraryType* type) {
  for (ceres::SparseLinearAlgebraLibraryType t : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE}) {
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

/// Linear solver by problem shape: Schur with the points eliminated when both points and other
/// blocks are free (dense for a reduced system up to kDenseMax columns), dense QR for small
/// problems (motion-only: one pose), sparse normal Cholesky otherwise.
void ChooseLinearSolver(BaState* s, ceres::Problem* cp, ceres::Solver::Options* options) {
  constexpr int kDenseMax = 300;
  int free_points = 0, free_other = 0;
  std::unordered_set<const double*> point_blocks;
  for (auto& pt : s->points) point_blocks.insert(pt.data());
  std::vector<double*> blocks;
  cp->GetParameterBlocks(&blocks);
  for (double* b : blocks) {
    if (cp->IsParameterBlockConstant(b)) continue;
    if (point_blocks.count(b) != 0) {
      ++free_points;
    } else {
      free_other += cp->ParameterBlockTangentSize(b);
    }
  }
  ceres::SparseLinearAlgebraLibraryType sparse = ceres::NO_SPARSE;
  const bool has_sparse = SparseAvailable(&sparse);
  options->sparse_linear_algebra_library_type = has_sparse ? sparse : ceres::NO_SPARSE;
  if (free_points > 0 && free_other > 0) {
    options->linear_solver_type =
        free_other <= kDenseMax || !has_sparse ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (double* b : blocks) ordering->AddElementToGroup(b, point_blocks.count(b) != 0 ? 0 : 1);
    options->linear_solver_ordering = ordering;
  } else if (3 * free_points + free_other <= kDenseMax || !has_sparse) {
    options->linear_solver_type = ceres::DENSE_QR;
  } else {
    options->linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
}

/// The outcome of one robust pass.
struct PassStats {
  double initial_cost = 0.0;  ///< 1/2 sum of robustified squares at the start.
  double final_cost = 0.0;    ///< The same at the end.
  int iterations = 0;         ///< Levenberg-Marquardt iterations.
  bool converged = false;     ///< Ended by a convergence criterion.
};

bool Included(const ResidualSpec& spec, const std::vector<bool>& inlier) {
  return spec.observation < 0 || inlier[static_cast<size_t>(spec.observation)];
}

/// One robust pass with Ceres: a fresh problem with every residual except rejected observations.
PassStats SolvePass(const BaConfig& config, const std::vector<ResidualSpec>& specs,
                    const std::vector<bool>& inlier, BaState* s) {
  PoseManifold pose_manifold;  // Outlive the problem (not owned by it).
  PlaneManifold plane_manifold;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(problem_options);
  for (const ResidualSpec& spec : specs) {
    if (!Included(spec, inlier)) continue;
    cp.AddResidualBlock(spec.cost.get(), spec.loss, spec.blocks.data(),
                        static_cast<int>(spec.blocks.size()));
  }
  SetUpBlocks(s, &pose_manifold, &plane_manifold, &cp);
  ceres::Solver::Options options;
  options.max_num_iterations = config.max_iterations;
  options.max_solver_time_in_seconds = config.max_solver_time_s;
  options.num_threads = config.num_threads;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ChooseLinearSolver(s, &cp, &options);
  PassStats stats;
  if (cp.NumResidualBlocks() == 0) {
    stats.converged = true;
    return stats;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(options, &cp, &summary);
  stats.initial_cost = summary.initial_cost;
  stats.final_cost = summary.final_cost;
  stats.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  stats.converged = summary.termination_type == ceres::CONVERGENCE;
  return stats;
}

// ------------------------------------------------------------- single-pose fast path

/// The only free parameter block of the included residuals when it is a pose (motion-only
/// tracking), else nullptr. Blocks are classified by their address in the state's arrays.
double* SingleFreePose(BaState* s, const std::vector<ResidualSpec>& specs,
                       const std::vector<bool>& inlier) {
  const auto is_pose = [&](const double* b) {
    return !s->poses.empty() && b >= s->poses.front().data() && b <= s->poses.back().data();
  };
  const auto in = [](const double* b, const auto& blocks) {
    return !blocks.empty() && b >= blocks.front().data() && b <= blocks.back().data();
  };
  double* free_pose = nullptr;
  for (const ResidualSpec& spec : specs) {
    if (!Included(spec, inlier)) continue;
    for (double* b : spec.blocks) {
      bool fixed = false;
      if (is_pose(b)) {
        fixed = s->pose_fixed[static_cast<size_t>(b - s->poses.front().data()) / kPoseParams];
      } else if (in(b, s->points)) {
        fixed = s->point_fixed[static_cast<size_t>(b - s->points.front().data()) / 3];
      } else if (in(b, s->planes)) {
        fixed = s->plane_fixed[static_cast<size_t>(b - s->planes.front().data()) / kPlaneParams];
      } else {
        return nullptr;  // A room centre: always free, not a pose.
      }
      if (fixed || b == free_pose) continue;
      if (free_pose != nullptr || !is_pose(b)) return nullptr;
      free_pose = b;
    }
  }
  return free_pose;
}

/// At most 6 residuals per factor: stack-allocated, so the 6x6 accumulation stays free of
/// allocations and GEMM dispatch.
using PoseJacobian = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::ColMajor, 6, 6>;
using SmallResidual = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 6, 1>;

/// Robustified cost of one residual with IRLS weight rho'(s); its tangent pose Jacobian in `J`
/// when non-null. False when the residual cannot be evaluated (e.g. behind the camera).
bool EvaluateOnPose(const ResidualSpec& spec, const double* pose, PoseJacobian* J, SmallResidual* r,
                    double* rho) {
  const int n = spec.cost->num_residuals();
  r->resize(n);
  std::array<double, 6 * kPoseParams> ambient;
  std::array<double*, 3> jacobians = {nullptr, nullptr, nullptr};
  for (size_t k = 0; k < spec.blocks.size(); ++k) {
    if (spec.blocks[k] == pose && J != nullptr) jacobians[k] = ambient.data();
  }
  if (!spec.cost->Evaluate(spec.blocks.data(), r->data(),
                           J != nullptr ? jacobians.data() : nullptr)) {
    return false;
  }
  const double sq = r->squaredNorm();
  if (spec.loss != nullptr) {
    spec.loss->Evaluate(sq, rho);
  } else {
    rho[0] = sq;
    rho[1] = 1.0;
  }
  if (J != nullptr) {
    *J = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, kPoseParams, Eigen::RowMajor>>(
             ambient.data(), n, kPoseParams)
             .leftCols<6>();
  }
  return std::isfinite(rho[0]);
}

/// Cost 1/2 sum rho over `active` at the current pose (+inf when one cannot be evaluated) and,
/// when H and g are non-null, the IRLS normal equations H = sum w J^T J, g = sum w J^T r.
double SinglePoseSystem(const std::vector<const ResidualSpec*>& active, const double* pose,
                        Eigen::Matrix<double, 6, 6>* H, Eigen::Matrix<double, 6, 1>* g) {
  PoseJacobian J;
  SmallResidual r;
  if (H != nullptr) {
    H->setZero();
    g->setZero();
  }
  double cost = 0.0;
  for (const ResidualSpec* spec : active) {
    double rho[3];
    if (!EvaluateOnPose(*spec, pose, H != nullptr ? &J : nullptr, &r, rho)) {
      return std::numeric_limits<double>::infinity();
    }
    cost += 0.5 * rho[0];
    if (H != nullptr) {
      H->noalias() += rho[1] * J.transpose().lazyProduct(J);
      g->noalias() += rho[1] * J.transpose().lazyProduct(r);
    }
  }
  return cost;
}

/// One robust pass for a problem whose only free block is the pose `pose` (motion-only): a 6x6
/// Levenberg-Marquardt with Ceres' default damping and tolerances, on the same residuals and
/// kernels (IRLS weights), without Ceres' per-solve overhead; each trial step is evaluated with
/// its Jacobians, which an accepted step reuses. Residuals that cannot be evaluated at the start
/// are left out of the pass (RejectOutliers then flags them).
PassStats SolveSinglePose(const BaConfig& config, const std::vector<ResidualSpec>& specs,
                          const std::vector<bool>& inlier, double* pose) {
  std::vector<const ResidualSpec*> active;
  SmallResidual r;
  for (const ResidualSpec& spec : specs) {
    double rho[3];
    if (Included(spec, inlier) && EvaluateOnPose(spec, pose, nullptr, &r, rho)) {
      active.push_back(&spec);
    }
  }
  const PoseManifold manifold;
  Eigen::Matrix<double, 6, 6> H, H_trial;
  Eigen::Matrix<double, 6, 1> g, g_trial;
  PassStats stats;
  double cost = SinglePoseSystem(active, pose, &H, &g);
  stats.initial_cost = cost;
  double mu = 1e-4;  // Ceres' initial trust-region radius 1e4.
  for (int it = 0; it < config.max_iterations && !stats.converged && !active.empty(); ++it) {
    Eigen::Matrix<double, 6, 6> A = H;
    A.diagonal() += mu * H.diagonal().cwiseMax(1e-6);
    const Eigen::Matrix<double, 6, 1> delta = A.ldlt().solve(-g);
    if (!delta.allFinite()) break;
    std::array<double, kPoseParams> old;
    std::copy(pose, pose + kPoseParams, old.begin());
    manifold.Plus(old.data(), delta.data(), pose);
    ++stats.iterations;
    const double trial_cost = SinglePoseSystem(active, pose, &H_trial, &g_trial);
    if (trial_cost < cost) {
      const double decrease = cost - trial_cost;
      cost = trial_cost;
      H = H_trial;
      g = g_trial;
      mu = std::max(mu / 3.0, 1e-32);
      const double x_norm = Eigen::Map<const Eigen::Vector3d>(pose).norm() + 1.0;
      stats.converged = decrease <= 1e-6 * cost || g.cwiseAbs().maxCoeff() <= 1e-10 ||
                        delta.norm() <= 1e-8 * x_norm;
    } else {
      std::copy(old.begin(), old.end(), pose);
      mu *= 4.0;
      stats.converged = mu > 1e32;  // No decrease possible: at a minimum to numerical precision.
    }
  }
  stats.final_cost = cost;
  stats.converged = stats.converged || active.empty();
  return stats;
}

/// Classifies every point observation by its chi-square at the current state (Evaluate failing,
/// e.g. behind the camera, counts as an outlier). Returns whether the classification changed.
bool RejectOutliers(const BaProblem& p, const BaConfig& config,
                    const std::vector<ResidualSpec>& specs, std::vector<bool>* inlier) {
  bool changed = false;
  for (const ResidualSpec& spec : specs) {
    if (spec.observation < 0) continue;
    const size_t o = static_cast<size_t>(spec.observation);
    double r[3];
    const bool ok = spec.cost->Evaluate(spec.blocks.data(), r, nullptr);
    const double chi2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const double threshold = p.observations[o].depth_m > 0.0 ? config.chi2_rgbd : config.chi2_mono;
    const bool is_inlier = ok && std::isfinite(chi2) && chi2 <= threshold;
    changed = changed || is_inlier != (*inlier)[o];
    (*inlier)[o] = is_inlier;
  }
  return changed;
}

BaResult WriteResult(const BaProblem& p, BaState* s, std::vector<bool> inlier) {
  BaResult result;
  result.poses = p.poses;
  for (BaPose& pose : result.poses) pose.T_camera_world = ParamsToPose(s->Pose(pose.id));
  result.points = p.points;
  for (BaPoint& point : result.points) {
    point.p_world = Eigen::Map<const Eigen::Vector3d>(s->Point(point.id));
  }
  result.planes = p.planes;
  for (BaPlane& plane : result.planes) plane.plane_world = ParamsToPlane(s->PlaneBlock(plane.id));
  result.rooms = p.rooms;
  for (size_t r = 0; r < result.rooms.size(); ++r) {
    result.rooms[r].centre_world = Eigen::Map<const Eigen::Vector3d>(s->rooms[r].data());
  }
  result.observation_inlier = std::move(inlier);
  return result;
}

}  // namespace

void BaProblem::Validate() const {
  try {
    camera.Validate();
  } catch (const std::invalid_argument& e) {
    Fail(Field("BaProblem.camera"), e.what());
  }
  const std::unordered_set<int> pose_ids = UniqueIds(poses, "poses");
  const std::unordered_set<int> point_ids = PointIds(points);
  const std::unordered_set<int> plane_ids = UniqueIds(planes, "planes");
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i].T_camera_world.matrix().allFinite()) {
      Fail(Field("poses", i, "T_camera_world"), "not finite");
    }
  }
  ValidateObservations(*this, pose_ids, point_ids);
  ValidatePlaneTerms(*this, pose_ids, point_ids, plane_ids);
  ValidatePriorsRoomsEdges(*this, pose_ids, plane_ids);
}

void BaConfig::Validate() const {
  if (max_iterations <= 0) Fail(Field("BaConfig.max_iterations"), "must be > 0");
  if (robust_passes < 1) Fail(Field("BaConfig.robust_passes"), "must be >= 1");
  RequirePositive(huber_delta_rgbd, Field("BaConfig.huber_delta_rgbd"));
  RequirePositive(huber_delta_mono, Field("BaConfig.huber_delta_mono"));
  RequirePositive(chi2_rgbd, Field("BaConfig.chi2_rgbd"));
  RequirePositive(chi2_mono, Field("BaConfig.chi2_mono"));
  if (!std::isfinite(huber_delta_plane)) {
    Fail(Field("BaConfig.huber_delta_plane"), "must be finite");
  }
  if (!std::isfinite(huber_delta_point_on_plane)) {
    Fail(Field("BaConfig.huber_delta_point_on_plane"), "must be finite");
  }
  RequirePositive(max_solver_time_s, Field("BaConfig.max_solver_time_s"));
  if (num_threads < 1) Fail(Field("BaConfig.num_threads"), "must be >= 1");
}

BaResult SolveBundleAdjustment(const BaProblem& problem, const BaConfig& config) {
  problem.Validate();
  config.Validate();
  BaState state = InitState(problem);
  const Losses losses(config);
  std::vector<ResidualSpec> specs;
  AddPointResiduals(problem, losses, &state, &specs);
  AddPlaneResiduals(problem, config, losses, &state, &specs);
  if (config.use_priors) AddPriors(problem, &state, &specs);
  if (config.use_rooms) AddRoomResiduals(problem, &state, &specs);
  AddRelativePoseResiduals(problem, &state, &specs);

  std::vector<bool> inlier(problem.observations.size(), true);
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  for (int pass = 0; pass < config.robust_passes; ++pass) {
    double* single_pose = config.fast_single_pose ? SingleFreePose(&state, specs, inlier) : nullptr;
    const PassStats stats = single_pose != nullptr
                                ? SolveSinglePose(config, specs, inlier, single_pose)
                                : SolvePass(config, specs, inlier, &state);
    if (pass == 0) initial_cost = stats.initial_cost;
    final_cost = stats.final_cost;
    iterations += stats.iterations;
    converged = stats.converged;
    // Same inlier set as this pass optimised: another pass would start at its optimum.
    if (!RejectOutliers(problem, config, specs, &inlier) && converged) break;
  }
  BaResult result = WriteResult(problem, &state, std::move(inlier));
  result.initial_cost = initial_cost;
  result.final_cost = final_cost;
  result.iterations = iterations;
  result.converged = converged;
  return result;
}

}  // namespace strux::slam
