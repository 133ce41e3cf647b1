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

/// A whitened cost function whose residuals and Jacobians are multiplied by `scale` (set between
/// robust passes): the factor with all its sigmas divided by `scale`.
class ScaledCost final : public ceres::CostFunction {
 public:
  explicit ScaledCost(std::unique_ptr<ceres::CostFunction> cost) : cost_(std::move(cost)) {
    set_num_residuals(cost_->num_residuals());
    *mutable_parameter_block_sizes() = cost_->parameter_block_sizes();
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!cost_->Evaluate(parameters, residuals, jacobians)) return false;
    if (scale == 1.0) return true;
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) residuals[i] *= scale;
    if (jacobians == nullptr) return true;
    for (size_t b = 0; b < parameter_block_sizes().size(); ++b) {
      if (jacobians[b] == nullptr) continue;
      for (int i = 0; i < n * parameter_block_sizes()[b]; ++i) jacobians[b][i] *= scale;
    }
    return true;
  }
  /// The unscaled factor.
  const ceres::CostFunction& base() const { return *cost_; }
  double scale = 1.0;  ///< Multiplies the whitened residuals (1 / the sigma inflation).

 private:
  std::unique_ptr<ceres::CostFunction> cost_;
};

/// The residuals of one plane landmark of one kind (its observations, or its points on it),
/// whose common noise inflation is estimated from their residuals
/// (BaConfig::plane_noise_from_residuals).
struct NoiseGroup {
  int plane_id = 0;
  bool points = false;      ///< Point-on-plane residuals (else plane observations).
  int residuals = 0;        ///< Scalar residuals in the group.
  double chi2 = 0.0;        ///< Sum of their unscaled whitened squares at the last estimate.
  double inflation = 1.0;   ///< Sigma multiplier in use (>= 1).
  double redundancy = 0.0;  ///< Expected chi2 of its residuals for a correct sigma.
};

/// One residual block, built once and added to the Ceres problem of every robust pass.
struct ResidualSpec {
  std::unique_ptr<ceres::CostFunction> cost;
  ceres::LossFunction* loss = nullptr;  ///< Not owned; nullptr = plain least squares.
  std::vector<double*> blocks;
  int observation = -1;  ///< Index into BaProblem::observations, -1 for other residuals.
  int noise_group = -1;  ///< Index into the NoiseGroups (cost is then a ScaledCost), else -1.
};

void Push(std::vector<ResidualSpec>* specs, ceres::CostFunction* cost, ceres::LossFunction* loss,
          std::vector<double*> blocks, int observation = -1, int noise_group = -1) {
  specs->push_back({std::unique_ptr<ceres::CostFunction>(cost), loss, std::move(blocks),
                    observation, noise_group});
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

/// Index of the noise group of (plane_id, points), created on first use.
int GroupOf(int plane_id, bool points, std::vector<NoiseGroup>* groups,
            std::unordered_map<long long, int>* index) {
  const long long key = 2LL * plane_id + (points ? 1 : 0);
  const auto [it, inserted] = index->emplace(key, static_cast<int>(groups->size()));
  if (inserted) groups->push_back({plane_id, points});
  return it->second;
}

/// The plane terms. With plane_noise_from_residuals each is wrapped in a ScaledCost of its
/// landmark's noise group (in `groups`); otherwise they are pushed as they are, so the default
/// bundle adjustment pays nothing for the estimate.
void AddPlaneResiduals(const BaProblem& p, const BaConfig& config, const Losses& losses, BaState* s,
                       std::vector<ResidualSpec>* specs, std::vector<NoiseGroup>* groups) {
  std::unordered_map<long long, int> index;
  const auto add = [&](ceres::CostFunction* cost, ceres::LossFunction* loss,
                       std::vector<double*> blocks, int plane_id, bool points) {
    if (!config.plane_noise_from_residuals) {
      Push(specs, cost, loss, std::move(blocks));
      return;
    }
    const int g = GroupOf(plane_id, points, groups, &index);
    (*groups)[static_cast<size_t>(g)].residuals += cost->num_residuals();
    Push(specs, new ScaledCost(std::unique_ptr<ceres::CostFunction>(cost)), loss, std::move(blocks),
         -1, g);
  };
  if (config.use_plane_observations) {
    for (const BaPlaneObservation& o : p.plane_observations) {
      add(new PlaneObservationFactor(o.plane_cam,
                                     PlaneSqrtInformation(o.sigma_normal_rad, o.sigma_offset_m)),
          losses.plane.get(), {s->Pose(o.pose_id), s->PlaneBlock(o.plane_id)}, o.plane_id, false);
    }
  }
  if (config.use_points_on_planes) {
    for (const BaPointOnPlane& m : p.points_on_planes) {
      add(new PointOnPlaneFactor(m.sigma_m), losses.point_on_plane.get(),
          {s->Point(m.point_id), s->PlaneBlock(m.plane_id)}, m.plane_id, true);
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

/// Per noise group, the sum of the unscaled whitened squares of its residuals at the current
/// state (residuals that cannot be evaluated are left out).
void GroupChi2(const std::vector<ResidualSpec>& specs, std::vector<NoiseGroup>* groups) {
  for (NoiseGroup& g : *groups) g.chi2 = 0.0;
  std::array<double, 3> r;
  for (const ResidualSpec& spec : specs) {
    if (spec.noise_group < 0) continue;
    const auto& cost = static_cast<const ScaledCost&>(*spec.cost).base();
    if (!cost.Evaluate(spec.blocks.data(), r.data(), nullptr)) continue;
    double sq = 0.0;
    for (int i = 0; i < cost.num_residuals(); ++i)
      sq += r[static_cast<size_t>(i)] * r[static_cast<size_t>(i)];
    if (std::isfinite(sq)) (*groups)[static_cast<size_t>(spec.noise_group)].chi2 += sq;
  }
}

/// Reference variance factor of the point observations: chi2 / dof of the inliers, dof = their
/// residuals minus the free points' and poses' freedom; 1 when not determined.
double PointReferenceVariance(const BaProblem& p, const std::vector<ResidualSpec>& specs,
                              const std::vector<bool>& inlier, const BaState& s) {
  double chi2 = 0.0;
  int residuals = 0;
  std::array<double, 3> r;
  for (const ResidualSpec& spec : specs) {
    if (spec.observation < 0 || !inlier[static_cast<size_t>(spec.observation)]) continue;
    if (!spec.cost->Evaluate(spec.blocks.data(), r.data(), nullptr)) continue;
    const bool depth = p.observations[static_cast<size_t>(spec.observation)].depth_m > 0.0;
    chi2 += r[0] * r[0] + r[1] * r[1] + (depth ? r[2] * r[2] : 0.0);
    residuals += depth ? 3 : 2;
  }
  const auto free_count = [](const std::vector<bool>& fixed) {
    return static_cast<int>(std::count(fixed.begin(), fixed.end(), false));
  };
  const int dof = residuals - 3 * free_count(s.point_fixed) - 6 * free_count(s.pose_fixed);
  return dof > 0 && chi2 > 0.0 ? chi2 / dof : 1.0;
}

/// Information (J^T J of the whitened point observations, Huber weights aside) of every free point
/// block that inlier observations constrain.
std::unordered_map<const double*, Eigen::Matrix3d> PointInformation(
    const std::vector<ResidualSpec>& specs, const std::vector<bool>& inlier) {
  std::unordered_map<const double*, Eigen::Matrix3d> info;
  std::array<double, 3> r;
  Eigen::Matrix<double, 3, kPoseParams, Eigen::RowMajor> J_pose;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> J_point;
  for (const ResidualSpec& spec : specs) {
    if (spec.observation < 0 || spec.blocks.size() != 2 ||
        !inlier[static_cast<size_t>(spec.observation)])
      continue;
    double* jacobians[2] = {J_pose.data(), J_point.data()};
    if (!spec.cost->Evaluate(spec.blocks.data(), r.data(), jacobians)) continue;
    auto [it, inserted] = info.emplace(spec.blocks[1], Eigen::Matrix3d::Zero());
    it->second += J_point.transpose() * J_point;
  }
  return info;
}

/// Expected whitened chi2 of every noise group for a correct sigma (Foerstner's redundancy):
/// residuals - 3 (the plane's freedom) for plane observations; for a point on a plane r =
/// 1 / (1 + n^T H_p^-1 n / sigma^2), the share of the distance its own observations (H_p) do
/// not absorb, summed over the group (1 for a fixed or otherwise unconstrained point).
void GroupRedundancy(const std::vector<ResidualSpec>& specs, const std::vector<bool>& inlier,
                     std::vector<NoiseGroup>* groups) {
  const auto info = PointInformation(specs, inlier);
  for (NoiseGroup& g : *groups) g.redundancy = g.points ? 0.0 : g.residuals - 3.0;
  for (const ResidualSpec& spec : specs) {
    if (spec.noise_group < 0) continue;
    NoiseGroup& g = (*groups)[static_cast<size_t>(spec.noise_group)];
    if (!g.points) continue;
    const auto it = info.find(spec.blocks[0]);
    double absorbed = 0.0;
    if (it != info.end()) {
      // Whitened Jacobian of the distance residual with respect to the point: n / sigma.
      double r;
      Eigen::Matrix<double, 1, 3, Eigen::RowMajor> J_point;
      Eigen::Matrix<double, 1, kPlaneParams, Eigen::RowMajor> J_plane;
      double* jacobians[2] = {J_point.data(), J_plane.data()};
      const auto& cost = static_cast<const ScaledCost&>(*spec.cost).base();
      if (cost.Evaluate(spec.blocks.data(), &r, jacobians)) {
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(it->second);
        if (ldlt.info() == Eigen::Success && ldlt.isPositive())
          absorbed = std::max(0.0, (J_point * ldlt.solve(J_point.transpose()))(0, 0));
      }
    }
    g.redundancy += 1.0 / (1.0 + absorbed);
  }
}

/// Variance-component estimation (Foerstner) of the plane terms, one step: each noise group's
/// variance factor chi2 / redundancy, relative to the point observations' (the reference the
/// solution is weighted against), inflates its sigmas by its square root when above 1; a group
/// with less than config.plane_noise_min_dof redundancy keeps 1. A landmark's points on it are
/// inflated at least as much as its observations: their residuals are mostly absorbed by the
/// free points, so a biased plane shows in its observations first. Writes the scales into the
/// ScaledCosts; returns whether an inflation changed by more than 5 %.
bool UpdatePlaneNoise(const BaConfig& config, const BaProblem& p,
                      const std::vector<ResidualSpec>& specs, const std::vector<bool>& inlier,
                      const BaState& s, std::vector<NoiseGroup>* groups) {
  GroupChi2(specs, groups);
  GroupRedundancy(specs, inlier, groups);
  const double reference = PointReferenceVariance(p, specs, inlier, s);
  std::unordered_map<int, double> observation_inflation;
  std::vector<double> inflation(groups->size(), 1.0);
  for (size_t i = 0; i < groups->size(); ++i) {
    const NoiseGroup& g = (*groups)[i];
    if (g.redundancy >= config.plane_noise_min_dof)
      inflation[i] = std::sqrt(std::max(1.0, g.chi2 / g.redundancy / reference));
    if (!g.points) observation_inflation[g.plane_id] = inflation[i];
  }
  bool changed = false;
  for (size_t i = 0; i < groups->size(); ++i) {
    NoiseGroup& g = (*groups)[i];
    const auto it = observation_inflation.find(g.plane_id);
    if (g.points && it != observation_inflation.end())
      inflation[i] = std::max(inflation[i], it->second);
    changed = changed || std::abs(inflation[i] / g.inflation - 1.0) > 0.05;
    g.inflation = inflation[i];
  }
  for (const ResidualSpec& spec : specs) {
    if (spec.noise_group < 0) continue;
    static_cast<ScaledCost&>(*spec.cost).scale =
        1.0 / (*groups)[static_cast<size_t>(spec.noise_group)].inflation;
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
  RequirePositive(plane_noise_min_dof, Field("BaConfig.plane_noise_min_dof"));
  if (plane_noise_passes < 1) Fail(Field("BaConfig.plane_noise_passes"), "must be >= 1");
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
  std::vector<NoiseGroup> groups;
  AddPlaneResiduals(problem, config, losses, &state, &specs, &groups);
  if (config.use_priors) AddPriors(problem, &state, &specs);
  if (config.use_rooms) AddRoomResiduals(problem, &state, &specs);
  AddRelativePoseResiduals(problem, &state, &specs);

  std::vector<bool> inlier(problem.observations.size(), true);
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  // Plane noise estimation may need more passes than the outlier rejection alone (each pass is
  // one variance-component step); they stop as soon as neither changes.
  const bool estimate_noise = !groups.empty();  // groups exist only with the estimate on
  const int passes = estimate_noise ? std::max(config.robust_passes, config.plane_noise_passes)
                                    : config.robust_passes;
  for (int pass = 0; pass < passes; ++pass) {
    double* single_pose = config.fast_single_pose ? SingleFreePose(&state, specs, inlier) : nullptr;
    const PassStats stats = single_pose != nullptr
                                ? SolveSinglePose(config, specs, inlier, single_pose)
                                : SolvePass(config, specs, inlier, &state);
    if (pass == 0) initial_cost = stats.initial_cost;
    final_cost = stats.final_cost;
    iterations += stats.iterations;
    converged = stats.converged;
    const bool reclassified = RejectOutliers(problem, config, specs, &inlier);
    const bool reweighted =
        estimate_noise && UpdatePlaneNoise(config, problem, specs, inlier, state, &groups);
    // Same inlier set and weights as this pass optimised: another pass would start at its optimum.
    if (!reclassified && !reweighted && converged) break;
  }
  BaResult result = WriteResult(problem, &state, std::move(inlier));
  result.plane_observation_inflation.assign(problem.planes.size(), 1.0);
  result.point_on_plane_inflation.assign(problem.planes.size(), 1.0);
  for (const NoiseGroup& g : groups) {
    const size_t i = static_cast<size_t>(state.plane_index.at(g.plane_id));
    (g.points ? result.point_on_plane_inflation : result.plane_observation_inflation)[i] =
        g.inflation;
  }
  result.initial_cost = initial_cost;
  result.final_cost = final_cost;
  result.iterations = iterations;
  result.converged = converged;
  return result;
}

}  // namespace strux::slam
