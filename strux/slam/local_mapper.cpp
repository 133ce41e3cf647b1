#include "strux/slam/local_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace strux::slam {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument(field + ": " + what);
}

/// Keyframes of the local window: `keyframe_id` and its most covisible keyframes.
std::vector<int> WindowOf(const SlamMap& map, int keyframe_id, int size) {
  std::vector<int> window = {keyframe_id};
  for (const auto& [kf, n] : map.CovisibleKeyframes(keyframe_id, 10)) {
    if (static_cast<int>(window.size()) >= size) break;
    window.push_back(kf);
  }
  return window;
}

}  // namespace

void ConstraintsConfig::Validate() const {
  Require(manhattan_tolerance_deg >= 0 && manhattan_tolerance_deg < 45,
          "constraints.manhattan_tolerance_deg", "must be in [0, 45)");
  Require(prior_sigma_deg > 0 && std::isfinite(prior_sigma_deg), "constraints.prior_sigma_deg",
          "must be > 0");
  Require(point_on_plane_sigma_m > 0, "constraints.point_on_plane_sigma_m", "must be > 0");
  Require(point_on_plane_max_m > 0, "constraints.point_on_plane_max_m", "must be > 0");
  Require(sigma_normal_min_deg > 0, "constraints.sigma_normal_min_deg", "must be > 0");
  Require(sigma_offset_min_m > 0, "constraints.sigma_offset_min_m", "must be > 0");
  Require(offset_sigma_per_m >= 0, "constraints.offset_sigma_per_m", "must be >= 0");
  Require(normal_sigma_lever_m > 0, "constraints.normal_sigma_lever_m", "must be > 0 metres");
  Require(gate_sigmas > 0, "constraints.gate_sigmas", "must be > 0");
}

void LocalMappingConfig::Validate() const {
  Require(max_point_depth_m > 0, "local_mapping.max_point_depth_m", "must be > 0");
  Require(window_keyframes >= 2, "local_mapping.window_keyframes", "must be >= 2");
  Require(max_fixed_keyframes >= 1, "local_mapping.max_fixed_keyframes", "must be >= 1");
  Require(cull_after_keyframes >= 1, "local_mapping.cull_after_keyframes", "must be >= 1");
  Require(min_observations >= 1, "local_mapping.min_observations", "must be >= 1");
  try {
    noise.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("local_mapping.noise.") + e.what());
  }
  ba.Validate();
  constraints.Validate();
}

LocalMapper::LocalMapper(LocalMappingConfig config, SensorConfig sensor)
    : config_(std::move(config)), sensor_(std::move(sensor)) {
  config_.Validate();
  sensor_.Validate();
}

int LocalMapper::InsertKeyframe(SlamMap& map, int keyframe_id) const {
  Keyframe& kf = map.keyframes()[static_cast<size_t>(keyframe_id)];
  for (const PlaneSighting& s : kf.planes) {
    PlaneLandmark& plane = map.PlaneLandmarkOf(s.plane_id, s.kind);
    ++plane.sightings;
    if (!plane.initialised) {
      plane.plane_world = s.plane_cam.Transformed(kf.T_world_camera);
      plane.initialised = true;
    }
  }
  int created = 0;
  for (size_t k = 0; k < kf.features.size(); ++k) {
    const Keypoint& kp = kf.features.keypoints[k];
    if (kf.point_of_keypoint[k] >= 0 || kp.depth_m <= 0 || kp.depth_m > config_.max_point_depth_m)
      continue;
    const Eigen::Vector3d p_cam = kf.features.PointCam(k);
    const int pid = map.AddPoint(kf.T_world_camera * p_cam, kf.features.descriptors[k], keyframe_id,
                                 static_cast<int>(k));
    ++created;
    const int plane_id = k < kf.plane_of_keypoint.size() ? kf.plane_of_keypoint[k] : -1;
    if (plane_id < 0) continue;
    for (const PlaneSighting& s : kf.planes)
      if (s.plane_id == plane_id &&
          std::abs(s.plane_cam.SignedDistance(p_cam)) < config_.constraints.point_on_plane_max_m)
        map.points()[static_cast<size_t>(pid)].plane_id = plane_id;
  }
  return created;
}

BaProblem LocalMapper::BuildLocalProblem(const SlamMap& map, int keyframe_id,
                                         const std::optional<Eigen::Vector3d>& up_world) const {
  return BuildProblem(map, WindowOf(map, keyframe_id, config_.window_keyframes), up_world);
}

BaProblem LocalMapper::BuildGlobalProblem(const SlamMap& map,
                                          const std::optional<Eigen::Vector3d>& up_world) const {
  std::vector<int> all;
  for (const Keyframe& kf : map.keyframes())
    if (!kf.bad) all.push_back(kf.id);
  return BuildProblem(map, all, up_world);
}

BaProblem LocalMapper::BuildProblem(const SlamMap& map, const std::vector<int>& window,
                                    const std::optional<Eigen::Vector3d>& up_world) const {
  BaProblem problem;
  if (!window.empty())
    problem.camera = map.keyframes()[static_cast<size_t>(window.front())].features.camera;
  const std::vector<int> points = map.PointsOf(window);
  std::vector<char> in_problem(map.keyframes().size(), 0);
  for (int kf : window) {
    // The oldest keyframe anchors the gauge: it stays fixed while it is in the window.
    problem.poses.push_back(
        {kf, map.keyframes()[static_cast<size_t>(kf)].T_world_camera.inverse(), kf == 0});
    in_problem[static_cast<size_t>(kf)] = 1;
  }
  for (int pid : points) {
    const MapPoint& p = map.points()[static_cast<size_t>(pid)];
    problem.points.push_back({pid, p.p_world, false});
    for (const auto& [kf, kp] : p.observations) {
      const Keyframe& k = map.keyframes()[static_cast<size_t>(kf)];
      if (k.bad) continue;
      if (!in_problem[static_cast<size_t>(kf)]) {
        if (static_cast<int>(problem.poses.size()) - static_cast<int>(window.size()) >=
            config_.max_fixed_keyframes)
          continue;
        problem.poses.push_back({kf, k.T_world_camera.inverse(), true});
        in_problem[static_cast<size_t>(kf)] = 1;
      }
      const Keypoint& key = k.features.keypoints[static_cast<size_t>(kp)];
      const double sigma_z =
          key.depth_m > 0 ? KeypointSigmaDepth(k.features, key, config_.noise, sensor_) : 1.0;
      problem.observations.push_back(
          {kf, pid, key.uv, key.depth_m, KeypointSigmaPx(k.features, key, config_.noise), sigma_z});
    }
  }
  if (config_.constraints.enabled) {
    std::vector<int> posed;
    for (const BaPose& p : problem.poses) posed.push_back(p.id);
    AddPlaneTerms(map, posed, up_world, &problem);
  }
  return problem;
}

void LocalMapper::AddPlaneTerms(const SlamMap& map, const std::vector<int>& keyframes,
                                const std::optional<Eigen::Vector3d>& up_world,
                                BaProblem* problem) const {
  const ConstraintsConfig& c = config_.constraints;
  std::vector<char> used(map.planes().size(), 0);
  for (int kf : keyframes) {
    const Keyframe& k = map.keyframes()[static_cast<size_t>(kf)];
    for (const PlaneSighting& s : k.planes) {
      const PlaneLandmark& landmark = map.planes()[static_cast<size_t>(s.plane_id)];
      if (!landmark.initialised) continue;
      const double sigma_n = std::max(s.sigma_normal_rad, c.sigma_normal_min_deg * kDegToRad);
      const double sigma_d = std::max(s.sigma_offset_m, c.sigma_offset_min_m);
      // Gate: a sighting that disagrees with the landmark at the keyframe's point-based pose
      // (a biased piece, a wrong association) would pull the poses instead of holding them.
      const Plane predicted = landmark.plane_world.Transformed(k.T_world_camera.inverse());
      const double angle =
          std::acos(std::clamp(predicted.normal.dot(s.plane_cam.normal), -1.0, 1.0));
      if (angle > c.gate_sigmas * sigma_n ||
          std::abs(predicted.d - s.plane_cam.d) > c.gate_sigmas * sigma_d)
        continue;
      used[static_cast<size_t>(s.plane_id)] = 1;
      if (c.plane_observations)
        problem->plane_observations.push_back({kf, s.plane_id, s.plane_cam, sigma_n, sigma_d});
    }
  }
  std::vector<PlaneLandmark> planes;
  for (const PlaneLandmark& p : map.planes())
    if (p.id >= 0 && used[static_cast<size_t>(p.id)]) {
      problem->planes.push_back({p.id, p.plane_world, false});
      planes.push_back(p);
    }
  if (c.points_on_planes)
    for (const BaPoint& p : problem->points) {
      const int plane_id = map.points()[static_cast<size_t>(p.id)].plane_id;
      if (plane_id < 0 || !used[static_cast<size_t>(plane_id)]) continue;
      // The same gate for points: one that has drifted off its plane is not pulled back to it.
      const Plane& plane = map.planes()[static_cast<size_t>(plane_id)].plane_world;
      if (std::abs(plane.SignedDistance(p.p_world)) > c.gate_sigmas * c.point_on_plane_sigma_m)
        continue;
      problem->points_on_planes.push_back({p.id, plane_id, c.point_on_plane_sigma_m});
    }
  problem->priors = StructuralPriors(planes, up_world, c);
}

LocalMappingReport LocalMapper::ApplyLocalResult(SlamMap& map, const BaProblem& problem,
                                                 const BaResult& result, int keyframe_id) const {
  LocalMappingReport report;
  for (const BaPose& p : result.poses) {
    if (p.fixed) continue;
    map.keyframes()[static_cast<size_t>(p.id)].T_world_camera = p.T_camera_world.inverse();
    ++report.keyframes_optimised;
  }
  for (const BaPoint& p : result.points)
    map.points()[static_cast<size_t>(p.id)].p_world = p.p_world;
  for (const BaPlane& p : result.planes)
    map.planes()[static_cast<size_t>(p.id)].plane_world = p.plane_world;
  report.planes = static_cast<int>(result.planes.size());
  for (size_t o = 0; o < problem.observations.size(); ++o) {
    if (result.observation_inlier[o]) continue;
    const BaPointObservation& obs = problem.observations[o];
    MapPoint& p = map.points()[static_cast<size_t>(obs.point_id)];
    Keyframe& kf = map.keyframes()[static_cast<size_t>(obs.pose_id)];
    auto it = std::find_if(p.observations.begin(), p.observations.end(),
                           [&](const auto& ob) { return ob.first == obs.pose_id; });
    if (it == p.observations.end()) continue;
    kf.point_of_keypoint[static_cast<size_t>(it->second)] = -1;
    p.observations.erase(it);
    ++report.outlier_observations;
    if (p.observations.empty()) map.ErasePoint(p.id);
  }
  report.culled_points = CullPoints(map, keyframe_id);
  return report;
}

int LocalMapper::CullPoints(SlamMap& map, int keyframe_id) const {
  int culled = 0;
  for (MapPoint& p : map.points()) {
    if (p.bad || keyframe_id - p.first_keyframe != config_.cull_after_keyframes) continue;
    if (static_cast<int>(p.observations.size()) < config_.min_observations) {
      map.ErasePoint(p.id);
      ++culled;
    }
  }
  return culled;
}

std::vector<BaPlanePrior> StructuralPriors(const std::vector<PlaneLandmark>& planes,
                                           const std::optional<Eigen::Vector3d>& up_world,
                                           const ConstraintsConfig& config) {
  std::vector<BaPlanePrior> priors;
  const double sigma = config.prior_sigma_deg * kDegToRad;
  const double tol = std::sin(config.manhattan_tolerance_deg * kDegToRad);
  for (size_t i = 0; i < planes.size(); ++i) {
    const PlaneLandmark& a = planes[i];
    if (up_world && a.kind == PlaneKind::kFloor && config.floor_along_gravity)
      priors.push_back({BaPlanePrior::Kind::kNormalAlong, a.id, -1, *up_world, sigma});
    if (a.kind != PlaneKind::kWall) continue;
    if (up_world && config.walls_vertical)
      priors.push_back({BaPlanePrior::Kind::kHorizontalNormal, a.id, -1, *up_world, sigma});
    if (!config.manhattan_walls) continue;
    for (size_t j = i + 1; j < planes.size(); ++j) {
      const PlaneLandmark& b = planes[j];
      if (b.kind != PlaneKind::kWall) continue;
      const double dot = a.plane_world.normal.dot(b.plane_world.normal);
      if (std::abs(dot) < tol) {
        priors.push_back(
            {BaPlanePrior::Kind::kPerpendicular, a.id, b.id, Eigen::Vector3d::UnitZ(), sigma});
      } else if (std::sqrt(std::max(0.0, 1.0 - dot * dot)) < tol) {
        priors.push_back({dot > 0 ? BaPlanePrior::Kind::kParallel : BaPlanePrior::Kind::kOpposite,
                          a.id, b.id, Eigen::Vector3d::UnitZ(), sigma});
      }
    }
  }
  return priors;
}

}  // namespace strux::slam
