#include "strux/mapping/component_map.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace strux::mapping {
namespace {

/// The observation's outline in `basis` (its centroid alone when it has no footprint).
Polygon2d Footprint(const PlaneBasis& basis, const Observation& obs,
                    const Eigen::Vector3d& centroid) {
  if (obs.footprint_world.empty()) return {ToPlane(basis, centroid)};
  return ProjectFootprint(basis, obs.footprint_world);
}

/// Adds keyframe `k` to the sorted unique list `keyframes`.
void AddKeyframe(std::vector<int>& keyframes, int k) {
  const auto it = std::lower_bound(keyframes.begin(), keyframes.end(), k);
  if (it == keyframes.end() || *it != k) keyframes.insert(it, k);
}

bool Usable(const Observation& obs) {
  const double n = obs.plane_world.normal.norm();
  return std::isfinite(obs.plane_world.d) && std::abs(n - 1.0) < 1e-3 &&
         std::isfinite(obs.sigma_m) && obs.sigma_m >= 0.0;
}

}  // namespace

ComponentMap::ComponentMap(ComponentMapConfig config) : config_(std::move(config)) {
  config_.Validate();
  cos_max_angle_ = std::cos(config_.association.max_angle_deg * M_PI / 180.0);
}

std::vector<int> ComponentMap::Update(const FrameObservations& frame,
                                      std::vector<ComponentMerge>* merges) {
  ++frames_;
  if (merges) merges->clear();
  UpdateUp(frame.up_world);
  SelectKeyframe(frame);
  std::vector<int> ids = AssociateObservations(frame);
  CountEvidence(frame);
  const int every = config_.reassociate_every_frames;
  if (every > 0 && frames_ % static_cast<size_t>(every) == 0) {
    std::vector<ComponentMerge> done = Reassociate();
    for (int& id : ids) id = id < 0 ? id : Resolve(id);
    if (merges) *merges = std::move(done);
  }
  RefreshValidity();
  return ids;
}

void ComponentMap::UpdateUp(const Eigen::Vector3d& up) {
  const double n = up.norm();
  if (!(n > 0.0) || !up.allFinite()) return;
  up_sum_ += up / n;
  if (up_sum_.norm() > 1e-9) up_ = up_sum_.normalized();
}

void ComponentMap::SelectKeyframe(const FrameObservations& frame) {
  const Keyframe next{frame.frame_index, frame.timestamp, frame.T_world_camera};
  if (keyframes_.empty()) {
    keyframes_.push_back(next);
    return;
  }
  const Eigen::Isometry3d& last = keyframes_.back().T_world_camera;
  const double moved = (frame.T_world_camera.translation() - last.translation()).norm();
  const Eigen::Matrix3d R = last.linear().transpose() * frame.T_world_camera.linear();
  const double turned_deg =
      Eigen::AngleAxisd(Eigen::Quaterniond(R).normalized()).angle() * 180.0 / M_PI;
  if (moved > config_.keyframe_min_translation_m || turned_deg > config_.keyframe_min_rotation_deg)
    keyframes_.push_back(next);
}

std::vector<int> ComponentMap::AssociateObservations(const FrameObservations& frame) {
  const std::vector<Observation>& obs = frame.observations;
  std::vector<int> ids(obs.size(), -1);
  // Accepted pieces first, larger first: new components are seeded by the best-supported
  // pieces, and a rejected plane can find a component created in this frame.
  std::vector<size_t> order(obs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (obs[a].accepted != obs[b].accepted) return obs[a].accepted;
    return obs[a].stats_world.count > obs[b].stats_world.count;
  });
  for (const size_t i : order) {
    const Observation& o = obs[i];
    if (!Usable(o)) continue;
    const Eigen::Vector3d centroid = ObservationCentroid(o);
    if (o.accepted) {
      const int match = BestMatch(o, centroid, /*same_label=*/true);
      if (match < 0) {
        ids[i] = CreateComponent(o, centroid, frame.frame_index);
      } else {
        GrowComponent(static_cast<size_t>(match), o, centroid, frame.frame_index);
        ids[i] = components_[static_cast<size_t>(match)].id;
      }
    }
    // A rejected plane votes on whatever it matches; an accepted piece on another label's.
    const int vote = BestMatch(o, centroid, /*same_label=*/false);
    if (vote >= 0 && (!o.accepted || components_[static_cast<size_t>(vote)].label != o.label))
      tracks_[static_cast<size_t>(vote)].voted_stamp = stamp();
  }
  return ids;
}

int ComponentMap::BestMatch(const Observation& obs, const Eigen::Vector3d& centroid,
                            bool same_label) const {
  int best = -1;
  double best_cost = 0.0;
  for (size_t i = 0; i < components_.size(); ++i) {
    const MapComponent& c = components_[i];
    if (same_label && c.label != obs.label) continue;
    if (!same_label && obs.accepted && c.label == obs.label) continue;
    // Cheap pre-filter (a dot product and a plane distance) before the polygon tests.
    if (obs.plane_world.normal.dot(c.plane_world.normal) < cos_max_angle_ ||
        std::abs(c.plane_world.SignedDistance(centroid)) > config_.association.max_offset_tol_m)
      continue;
    const auto cost = MatchObservation(obs, centroid, c, Sigma(i), config_.association);
    if (cost && (best < 0 || *cost < best_cost)) best = static_cast<int>(i), best_cost = *cost;
  }
  return best;
}

int ComponentMap::CreateComponent(const Observation& obs, const Eigen::Vector3d& centroid,
                                  size_t frame) {
  MapComponent c;
  c.id = static_cast<int>(parent_.size());
  parent_.push_back(c.id);
  c.label = obs.label;
  c.plane_world = obs.plane_world;
  c.stats_world = obs.stats_world;
  c.basis = MakeBasis(c.plane_world, centroid, up_, Eigen::Vector3d::UnitX());
  RefinePlane(c);
  InsertSegment(c.segments, Footprint(c.basis, obs, centroid), 1, config_.segments);
  c.first_frame = frame;
  components_.push_back(std::move(c));
  // One observation's spread is its own depth noise until others scatter about it.
  tracks_.push_back({obs.sigma_m * obs.sigma_m, 1.0, -1, -1});
  MarkObserved(components_.size() - 1, frame);
  return components_.back().id;
}

void ComponentMap::GrowComponent(size_t index, const Observation& obs,
                                 const Eigen::Vector3d& centroid, size_t frame) {
  MapComponent& c = components_[index];
  Track& t = tracks_[index];
  // The residual before the observation moves the plane: the honest predictive spread.
  const double r = c.plane_world.SignedDistance(centroid);
  t.offset_sq_sum_m2 += r * r;
  t.offset_count += 1.0;
  c.stats_world.Merge(obs.stats_world);
  RefinePlane(c);
  InsertSegment(c.segments, Footprint(c.basis, obs, centroid), 1, config_.segments);
  MarkObserved(index, frame);
}

void ComponentMap::MarkObserved(size_t index, size_t frame) {
  MapComponent& c = components_[index];
  Track& t = tracks_[index];
  c.last_frame = std::max(c.last_frame, frame);
  AddKeyframe(c.keyframes, static_cast<int>(keyframes_.size()) - 1);
  if (t.observed_stamp == stamp()) return;  // once per frame, however many pieces
  t.observed_stamp = stamp();
  ++c.observations;
}

void ComponentMap::RefinePlane(MapComponent& comp) const {
  const auto fit = comp.stats_world.Fit();
  // Collinear or too few points give no normal: keep the current plane.
  if (!fit || !(fit->eigenvalues(1) > 1e-8) || !fit->plane.normal.allFinite()) return;
  Plane p = fit->plane;  // Fit orients toward the world origin; keep the free-space side.
  if (p.normal.dot(comp.plane_world.normal) < 0.0) p = {-p.normal, -p.d};
  const PlaneBasis basis = MakeBasis(p, comp.basis.origin_world, up_, comp.basis.axis_u);
  Rebase(comp.segments, comp.basis, basis);
  comp.plane_world = p;
  comp.basis = basis;
}

void ComponentMap::CountEvidence(const FrameObservations& frame) {
  for (size_t i = 0; i < components_.size(); ++i) {
    MapComponent& c = components_[i];
    const Track& t = tracks_[i];
    if (t.observed_stamp == stamp()) continue;
    if (t.voted_stamp == stamp()) {
      ++c.other_label_votes;  // seen, but not as its label
      continue;
    }
    const ComponentView view =
        ViewOf(c, Sigma(i), frame.visibility, frame.T_world_camera, config_.evidence);
    if (view.visible < config_.evidence.min_visible_fraction) continue;
    ++c.missed;
    // Most of it in view and the depth behind it: this view saw through the surface.
    if (view.seen_through >= config_.evidence.min_visible_fraction) ++c.seen_through;
  }
}

std::vector<ComponentMerge> ComponentMap::Reassociate() {
  std::vector<ComponentMerge> merges;
  std::vector<bool> dead(components_.size(), false);
  // Passes until nothing merges: a grown survivor may now reach a component it skipped.
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < components_.size(); ++i) {
      for (size_t j = i + 1; j < components_.size() && !dead[i]; ++j) {
        if (dead[j] || components_[i].label != components_[j].label) continue;
        if (components_[i].plane_world.normal.dot(components_[j].plane_world.normal) <
            cos_max_angle_)
          continue;
        if (!MatchComponents(components_[i], Sigma(i), components_[j], Sigma(j),
                             config_.association))
          continue;
        merges.emplace_back(components_[j].id, components_[i].id);
        Absorb(i, j);
        dead[j] = true;
        changed = true;
      }
    }
  }
  size_t kept = 0;
  for (size_t i = 0; i < components_.size(); ++i) {
    if (dead[i]) continue;
    if (kept != i) {  // never self-move: it would empty the vectors
      components_[kept] = std::move(components_[i]);
      tracks_[kept] = tracks_[i];
    }
    ++kept;
  }
  components_.resize(kept);
  tracks_.resize(kept);
  for (ComponentMerge& m : merges) m.second = Resolve(m.second);
  RefreshValidity();
  return merges;
}

void ComponentMap::Absorb(size_t survivor, size_t absorbed) {
  MapComponent& a = components_[survivor];
  const MapComponent& b = components_[absorbed];
  Track& ta = tracks_[survivor];
  const Track& tb = tracks_[absorbed];
  ta.offset_sq_sum_m2 += tb.offset_sq_sum_m2;
  ta.offset_count += tb.offset_count;
  ta.observed_stamp = std::max(ta.observed_stamp, tb.observed_stamp);
  ta.voted_stamp = std::max(ta.voted_stamp, tb.voted_stamp);
  a.stats_world.Merge(b.stats_world);
  RefinePlane(a);
  std::vector<Segment> moved = b.segments;
  Rebase(moved, b.basis, a.basis);
  for (Segment& s : moved) {
    InsertSegment(a.segments, std::move(s.polygon_plane), s.observations, config_.segments);
  }
  a.observations += b.observations;
  a.missed += b.missed;
  a.seen_through += b.seen_through;
  a.other_label_votes += b.other_label_votes;
  a.first_frame = std::min(a.first_frame, b.first_frame);
  a.last_frame = std::max(a.last_frame, b.last_frame);
  for (const int k : b.keyframes) AddKeyframe(a.keyframes, k);
  parent_[static_cast<size_t>(b.id)] = a.id;
}

void ComponentMap::RefreshValidity() {
  for (MapComponent& c : components_) c.valid = IsReliable(c, config_.evidence);
}

double ComponentMap::Sigma(size_t index) const {
  const Track& t = tracks_[index];
  return t.offset_count > 0.0 ? std::sqrt(t.offset_sq_sum_m2 / t.offset_count) : 0.0;
}

int ComponentMap::Resolve(int id) const {
  if (id < 0 || static_cast<size_t>(id) >= parent_.size()) return -1;
  int root = id;
  while (parent_[static_cast<size_t>(root)] != root) root = parent_[static_cast<size_t>(root)];
  while (parent_[static_cast<size_t>(id)] != root) {
    const int next = parent_[static_cast<size_t>(id)];
    parent_[static_cast<size_t>(id)] = root;
    id = next;
  }
  return root;
}

const MapComponent* ComponentMap::Find(int id) const {
  const int live = Resolve(id);
  const auto it = std::lower_bound(components_.begin(), components_.end(), live,
                                   [](const MapComponent& c, int v) { return c.id < v; });
  return it != components_.end() && it->id == live ? &*it : nullptr;
}

double ComponentMap::OffsetSigma(int id) const {
  const MapComponent* c = Find(id);
  return c ? Sigma(static_cast<size_t>(c - components_.data())) : 0.0;
}

std::vector<MapComponent> ComponentMap::ReliableComponents() const {
  std::vector<MapComponent> out;
  for (const MapComponent& c : components_) {
    if (c.valid) out.push_back(c);
  }
  return out;
}

}  // namespace strux::mapping
