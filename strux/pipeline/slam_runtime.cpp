#include "strux/pipeline/slam_runtime.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "strux/pipeline/component_mask.hpp"

namespace strux::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Plane landmark kind of a component label (walls and floors only).
std::optional<slam::PlaneKind> KindOf(semantics::SemanticClass label) {
  if (label == semantics::SemanticClass::kWall) return slam::PlaneKind::kWall;
  if (label == semantics::SemanticClass::kFloor) return slam::PlaneKind::kFloor;
  return std::nullopt;
}

}  // namespace

/// A keyframe waiting for local mapping.
struct SlamRuntime::Job {
  int index = -1;                      ///< Position in keyframe_of_job_.
  RgbdFrame frame;                     ///< The frame, posed with the tracking estimate.
  slam::FeatureFrame features;         ///< Its features.
  std::vector<int> point_of_keypoint;  ///< Tracked map points.
};

void SlamConfig::Validate() const {
  tracking.Validate();
  local_mapping.Validate();
  loop_closing.Validate();
  if (global_ba_iterations < 0 || global_ba_iterations > 1000)
    throw std::invalid_argument("slam.global_ba_iterations: must be in [0, 1000]");
  if (max_queued_keyframes < 1)
    throw std::invalid_argument("slam.max_queued_keyframes: must be >= 1");
}

namespace {

/// The synchronous mode promises the same result on every run, and a solver stopped by a
/// wall-time limit returns whatever it reached by then, which depends on the machine's load
/// (docs/benchmarks.md, issue 11). So without the mapping thread, the bundle adjustments and
/// the pose graph run to their iteration limits; their time limits bound only threaded runs.
SlamConfig WithoutWallTimeLimits(SlamConfig config, bool threaded) {
  config.Validate();  // the user's limits, before they are lifted
  if (threaded) return config;
  constexpr double kUnlimitedS = 1e9;  // Ceres's own default
  config.local_mapping.ba.max_solver_time_s = kUnlimitedS;
  config.loop_closing.pose_graph.max_solver_time_s = kUnlimitedS;
  config.tracking.motion_only.max_solver_time_s = kUnlimitedS;
  return config;
}

}  // namespace

SlamRuntime::SlamRuntime(SlamConfig config, const SensorConfig& sensor, const MapConfig& map_config,
                         FeatureFn features, ComponentsFn components, bool threaded)
    : config_(WithoutWallTimeLimits(std::move(config), threaded)),
      sensor_(sensor),
      features_(std::move(features)),
      components_(std::move(components)),
      threaded_(threaded),
      tracker_(config_.tracking, sensor),
      mapper_(config_.local_mapping, sensor),
      closer_(config_.loop_closing, sensor),
      building_map_(map_config, sensor, std::nullopt) {
  if (!features_) throw std::invalid_argument("SlamRuntime: no feature extractor");
  if (threaded_) mapping_thread_ = std::thread([this] { MappingLoop(); });
}

SlamRuntime::~SlamRuntime() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stopping_ = true;
  }
  queue_cv_.notify_all();
  if (mapping_thread_.joinable()) mapping_thread_.join();
}

SlamFrameReport SlamRuntime::Step(const RgbdFrame& frame) {
  SlamFrameReport report;
  report.frame_index = frame.index;
  report.timestamp = frame.timestamp;
  auto t0 = Clock::now();
  slam::FeatureFrame features = features_(frame);
  report.features_ms = MsSince(t0);
  report.keypoints = static_cast<int>(features.size());
  t0 = Clock::now();
  slam::TrackResult r;
  TrackedFrame tracked;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    ApplyMapperFeedback();
    r = tracker_.Track(features, frame.timestamp, map_);
    if (r.T_world_camera && r.reference_keyframe >= 0) {
      const slam::Keyframe& ref = map_.keyframes()[static_cast<size_t>(r.reference_keyframe)];
      tracked.reference_keyframe = ref.id;
      tracked.T_ref_camera = ref.T_world_camera.inverse() * *r.T_world_camera;
    }
  }
  report.tracking_ms = MsSince(t0);
  report.state = r.state;
  report.matches = r.matches;
  report.inliers = r.inliers;
  report.T_world_camera = r.T_world_camera;
  if (!r.T_world_camera) return report;
  tracked.frame_index = frame.index;
  tracked.timestamp = frame.timestamp;
  tracked.T_world_camera = *r.T_world_camera;
  bool queue_full = false;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_full = static_cast<int>(queue_.size()) >= config_.max_queued_keyframes;
  }
  // Later keyframes are skipped while mapping is behind (tracking never waits for it).
  if (r.new_keyframe && !queue_full) {
    Job job;
    {
      // The mapping thread writes keyframe_of_job_ entries under the map lock.
      std::lock_guard<std::mutex> lock(map_mutex_);
      job.index = static_cast<int>(keyframe_of_job_.size());
      keyframe_of_job_.push_back(-1);
    }
    job.frame = frame;
    job.frame.T_world_camera = *r.T_world_camera;
    job.features = std::move(features);
    job.point_of_keypoint = std::move(r.point_of_keypoint);
    tracked.job = job.index;
    report.keyframe = true;
    Enqueue(std::move(job));
  }
  frames_.push_back(tracked);
  return report;
}

void SlamRuntime::ApplyMapperFeedback() {
  // The new keyframe becomes the reference first, so that its own move by the bundle
  // adjustment also corrects the last pose (exact in the synchronous mode, where the last frame
  // is that keyframe).
  if (feedback_.latest_keyframe >= 0) tracker_.OnKeyframe(feedback_.latest_keyframe);
  feedback_.latest_keyframe = -1;
  for (const auto& [kf, poses] : feedback_.moved)
    tracker_.OnKeyframeMoved(kf, poses.first, poses.second);
  feedback_.moved.clear();
}

void SlamRuntime::Enqueue(Job job) {
  // The first keyframe starts the map: inline, so that the next frame has a map to track.
  if (!threaded_ || job.index == 0) {
    ProcessJob(job);
    std::lock_guard<std::mutex> lock(map_mutex_);
    ApplyMapperFeedback();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(job));
  }
  queue_cv_.notify_all();
}

void SlamRuntime::MappingLoop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    ProcessJob(job);
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      busy_ = false;
    }
    queue_cv_.notify_all();
  }
}

void SlamRuntime::ProcessJob(Job& job) {
  auto t0 = Clock::now();
  slam::Keyframe kf;
  kf.frame_index = job.frame.index;
  kf.timestamp = job.frame.timestamp;
  kf.features = std::move(job.features);
  kf.point_of_keypoint = std::move(job.point_of_keypoint);
  Associate(job, &kf);
  const double components_ms = MsSince(t0);
  int id = -1;
  slam::BaProblem problem;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    // The keyframe's pose is the tracking estimate corrected by whatever local mapping moved
    // its reference keyframe by since (the tracker applies the same correction).
    kf.T_world_camera = *job.frame.T_world_camera;
    id = map_.AddKeyframe(std::move(kf));
    keyframe_of_job_[static_cast<size_t>(job.index)] = id;
    mapper_.InsertKeyframe(map_, id);
    if (id > 0) problem = mapper_.BuildLocalProblem(map_, id, UpWorldLocked());
    stats_.components_ms.push_back(components_ms);
    ++stats_.keyframes;
  }
  slam::BaResult result;
  t0 = Clock::now();
  if (id > 0) result = slam::SolveBundleAdjustment(problem, config_.local_mapping.ba);
  const double ba_ms = MsSince(t0);
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    if (id > 0) {
      NoteMoved(result);
      mapper_.ApplyLocalResult(map_, problem, result, id);
      stats_.ba_ms.push_back(ba_ms);
    }
    feedback_.latest_keyframe = id;
    stats_.plane_landmarks = static_cast<int>(map_.planes().size());
  }
  CloseLoop(id);
}

void SlamRuntime::NoteMoved(const slam::BaResult& result) {
  for (const slam::BaPose& p : result.poses)
    if (!p.fixed)
      feedback_.moved.push_back({p.id,
                                 {map_.keyframes()[static_cast<size_t>(p.id)].T_world_camera,
                                  p.T_camera_world.inverse()}});
}

void SlamRuntime::CloseLoop(int keyframe_id) {
  std::optional<slam::Loop> loop;
  slam::BaProblem graph;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    loop = closer_.DetectAndIndex(map_, keyframe_id);
    if (!loop) return;
    graph = closer_.BuildPoseGraph(map_, *loop);
  }
  const slam::BaResult result = slam::SolveBundleAdjustment(graph, config_.loop_closing.pose_graph);
  std::lock_guard<std::mutex> lock(map_mutex_);
  NoteMoved(result);
  closer_.ApplyPoseGraph(map_, result);
  ++stats_.loops;
  stats_.loop_keyframes.emplace_back(loop->current, loop->loop);
}

void SlamRuntime::Associate(const Job& job, slam::Keyframe* keyframe) {
  if (!components_ || !config_.local_mapping.constraints.enabled) return;
  FrameResult result = components_(job.frame);
  result.T_world_camera = job.frame.T_world_camera;
  const std::vector<int> ids = building_map_.Add(job.frame, result);
  keyframe->planes = Sightings(result, ids);
  NoteUp(result, *job.frame.T_world_camera);
  // Keypoints inside a component's pixels lie on its plane (tested again when made points).
  const Image<uint16_t> mask = ComponentMask(result);
  keyframe->plane_of_keypoint.assign(keyframe->features.size(), -1);
  for (size_t k = 0; k < keyframe->features.size(); ++k) {
    const Eigen::Vector2d& uv = keyframe->features.keypoints[k].uv;
    const int u = static_cast<int>(uv.x()), v = static_cast<int>(uv.y());
    if (u < 0 || v < 0 || u >= mask.width || v >= mask.height) continue;
    const int c = static_cast<int>(mask.at(u, v)) - 1;
    if (c >= 0 && static_cast<size_t>(c) < ids.size() && ids[static_cast<size_t>(c)] >= 0)
      keyframe->plane_of_keypoint[k] = building_map_.map().Resolve(ids[static_cast<size_t>(c)]);
  }
  // Components the map merged since are one plane landmark.
  std::lock_guard<std::mutex> lock(map_mutex_);
  for (const slam::PlaneLandmark& p : std::vector<slam::PlaneLandmark>(map_.planes()))
    if (p.id >= 0 && building_map_.map().Resolve(p.id) != p.id &&
        building_map_.map().Resolve(p.id) >= 0)
      map_.MergePlane(p.id, building_map_.map().Resolve(p.id));
}

std::vector<slam::PlaneSighting> SlamRuntime::Sightings(const FrameResult& result,
                                                        const std::vector<int>& ids) const {
  std::vector<slam::PlaneSighting> out;
  for (size_t c = 0; c < result.components.size(); ++c) {
    const components::Component& comp = result.components[c];
    const auto kind = KindOf(comp.label);
    if (!kind || ids[c] < 0) continue;
    slam::PlaneSighting s;
    s.plane_id = building_map_.map().Resolve(ids[c]);
    s.kind = *kind;
    s.plane_cam = comp.plane_cam;
    // Systematic depth error does not average out over a component's pixels: its offset is as
    // uncertain as one pixel's depth plus the calibration error at its range, and its tilt is
    // that over the lever of a component.
    const slam::ConstraintsConfig& k = config_.local_mapping.constraints;
    const double range_m = comp.centroid_cam.norm();
    s.sigma_offset_m = sensor_.depth_noise.Sigma(range_m) + k.offset_sigma_per_m * range_m;
    s.sigma_normal_rad = s.sigma_offset_m / k.normal_sigma_lever_m;
    out.push_back(s);
  }
  return out;
}

void SlamRuntime::NoteUp(const FrameResult& result, const Eigen::Isometry3d& T_world_camera) {
  if (result.up_source == components::UpSource::kPrior) return;
  std::lock_guard<std::mutex> lock(map_mutex_);
  up_sum_ += T_world_camera.linear() * result.up_cam.normalized();
  ++up_count_;
}

std::optional<Eigen::Vector3d> SlamRuntime::UpWorld() const {
  std::lock_guard<std::mutex> lock(map_mutex_);
  return UpWorldLocked();
}

std::optional<Eigen::Vector3d> SlamRuntime::UpWorldLocked() const {
  if (up_count_ < 3 || up_sum_.norm() < 0.5 * up_count_) return std::nullopt;
  return up_sum_.normalized();
}

void SlamRuntime::Finish() {
  if (threaded_) {
    std::unique_lock<std::mutex> lock(queue_mutex_);
    queue_cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
  }
  if (!config_.global_bundle_adjustment || map_.keyframes().size() < 2) return;
  std::lock_guard<std::mutex> lock(map_mutex_);
  const auto t0 = Clock::now();
  const slam::BaProblem problem = mapper_.BuildGlobalProblem(map_, UpWorldLocked());
  slam::BaConfig ba = config_.local_mapping.ba;
  ba.max_iterations = config_.global_ba_iterations;
  const slam::BaResult result = slam::SolveBundleAdjustment(problem, ba);
  mapper_.ApplyLocalResult(map_, problem, result, -1);
  stats_.global_ba_ms = MsSince(t0);
}

std::vector<SlamPose> SlamRuntime::Trajectory() const {
  std::lock_guard<std::mutex> lock(map_mutex_);
  std::vector<SlamPose> out;
  for (const TrackedFrame& f : frames_) {
    SlamPose p{f.frame_index, f.timestamp, f.T_world_camera};
    const int own = f.job >= 0 ? keyframe_of_job_[static_cast<size_t>(f.job)] : -1;
    if (own >= 0)
      p.T_world_camera = map_.keyframes()[static_cast<size_t>(own)].T_world_camera;
    else if (f.reference_keyframe >= 0)
      p.T_world_camera =
          map_.keyframes()[static_cast<size_t>(f.reference_keyframe)].T_world_camera *
          f.T_ref_camera;
    out.push_back(p);
  }
  return out;
}

}  // namespace strux::pipeline
