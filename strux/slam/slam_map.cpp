#include "strux/slam/slam_map.hpp"

#include <algorithm>
#include <unordered_map>

namespace strux::slam {

int SlamMap::AddKeyframe(Keyframe keyframe) {
  keyframe.id = static_cast<int>(keyframes_.size());
  keyframe.point_of_keypoint.resize(keyframe.features.size(), -1);
  const int id = keyframe.id;
  keyframes_.push_back(std::move(keyframe));
  const std::vector<int>& of = keyframes_.back().point_of_keypoint;
  for (size_t k = 0; k < of.size(); ++k) {
    if (of[k] < 0) continue;
    MapPoint& p = points_[static_cast<size_t>(of[k])];
    if (p.bad) {
      keyframes_.back().point_of_keypoint[k] = -1;
      continue;
    }
    p.observations.emplace_back(id, static_cast<int>(k));
  }
  return id;
}

int SlamMap::AddPoint(const Eigen::Vector3d& p_world, const Descriptor& descriptor, int keyframe_id,
                      int keypoint) {
  MapPoint p;
  p.id = static_cast<int>(points_.size());
  p.p_world = p_world;
  p.descriptor = descriptor;
  p.first_keyframe = keyframe_id;
  points_.push_back(p);
  AddObservation(p.id, keyframe_id, keypoint);
  return p.id;
}

void SlamMap::AddObservation(int point_id, int keyframe_id, int keypoint) {
  Keyframe& kf = keyframes_[static_cast<size_t>(keyframe_id)];
  int& slot = kf.point_of_keypoint[static_cast<size_t>(keypoint)];
  if (slot == point_id) return;
  slot = point_id;
  points_[static_cast<size_t>(point_id)].observations.emplace_back(keyframe_id, keypoint);
}

void SlamMap::ErasePoint(int point_id) {
  MapPoint& p = points_[static_cast<size_t>(point_id)];
  if (p.bad) return;
  p.bad = true;
  for (const auto& [kf, kp] : p.observations) {
    int& slot = keyframes_[static_cast<size_t>(kf)].point_of_keypoint[static_cast<size_t>(kp)];
    if (slot == point_id) slot = -1;
  }
  p.observations.clear();
}

PlaneLandmark& SlamMap::PlaneLandmarkOf(int id, PlaneKind kind) {
  if (id >= static_cast<int>(planes_.size())) planes_.resize(static_cast<size_t>(id) + 1);
  PlaneLandmark& plane = planes_[static_cast<size_t>(id)];
  if (plane.id < 0) {
    plane.id = id;
    plane.kind = kind;
  }
  return plane;
}

void SlamMap::MergePlane(int from, int into) {
  if (from == into || from < 0 || from >= static_cast<int>(planes_.size())) return;
  const PlaneKind kind = planes_[static_cast<size_t>(from)].kind;
  PlaneLandmark& survivor = PlaneLandmarkOf(into, kind);
  PlaneLandmark& gone = planes_[static_cast<size_t>(from)];  // PlaneLandmarkOf may reallocate
  if (!survivor.initialised && gone.initialised) {
    survivor.plane_world = gone.plane_world;
    survivor.initialised = true;
  }
  survivor.sightings += gone.sightings;
  gone.sightings = 0;
  gone.initialised = false;
  for (Keyframe& kf : keyframes_) {
    for (PlaneSighting& s : kf.planes)
      if (s.plane_id == from) s.plane_id = into;
    for (int& p : kf.plane_of_keypoint)
      if (p == from) p = into;
  }
  for (MapPoint& p : points_)
    if (p.plane_id == from) p.plane_id = into;
}

std::vector<std::pair<int, int>> SlamMap::CovisibleKeyframes(int keyframe_id,
                                                             int min_shared) const {
  std::unordered_map<int, int> shared;
  for (int pid : keyframes_[static_cast<size_t>(keyframe_id)].point_of_keypoint) {
    if (pid < 0) continue;
    for (const auto& obs : points_[static_cast<size_t>(pid)].observations)
      if (obs.first != keyframe_id) ++shared[obs.first];
  }
  std::vector<std::pair<int, int>> out;
  for (const auto& [kf, n] : shared)
    if (n >= min_shared && !keyframes_[static_cast<size_t>(kf)].bad) out.emplace_back(kf, n);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first > b.first;
  });
  return out;
}

std::vector<int> SlamMap::PointsOf(const std::vector<int>& keyframe_ids) const {
  std::vector<char> seen(points_.size(), 0);
  std::vector<int> out;
  for (int kf : keyframe_ids)
    for (int pid : keyframes_[static_cast<size_t>(kf)].point_of_keypoint)
      if (pid >= 0 && !seen[static_cast<size_t>(pid)] && !points_[static_cast<size_t>(pid)].bad) {
        seen[static_cast<size_t>(pid)] = 1;
        out.push_back(pid);
      }
  return out;
}

int SlamMap::TrackedPoints(int keyframe_id, int min_observations) const {
  int n = 0;
  for (int pid : keyframes_[static_cast<size_t>(keyframe_id)].point_of_keypoint) {
    if (pid < 0) continue;
    const MapPoint& p = points_[static_cast<size_t>(pid)];
    n += !p.bad && static_cast<int>(p.observations.size()) >= min_observations;
  }
  return n;
}

size_t SlamMap::GoodPoints() const {
  return static_cast<size_t>(
      std::count_if(points_.begin(), points_.end(), [](const MapPoint& p) { return !p.bad; }));
}

}  // namespace strux::slam
