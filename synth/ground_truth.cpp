#include "synth/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace strux::synth {

namespace {

/// Lookup table instance id -> component id (-1 for non-building surfaces / unknown ids).
std::vector<int> InstanceToComponent(const GroundTruthScene& scene) {
  int max_id = 0;
  for (const auto& s : scene.surfaces) max_id = std::max(max_id, s.id);
  std::vector<int> table(static_cast<size_t>(max_id) + 1, -1);
  for (const auto& s : scene.surfaces) table[static_cast<size_t>(s.id)] = s.component_id;
  return table;
}

}  // namespace

const GtSurface* GroundTruthScene::Surface(int id) const {
  // The simulator writes surfaces in id order (id = index + 1): O(1) in the usual case.
  if (id >= 1 && static_cast<size_t>(id) <= surfaces.size() &&
      surfaces[static_cast<size_t>(id) - 1].id == id) {
    return &surfaces[static_cast<size_t>(id) - 1];
  }
  for (const auto& s : surfaces) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

void GroundTruthScene::Validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("ground-truth scene: " + what);
  };
  for (size_t i = 0; i < components.size(); ++i) {
    const auto& c = components[i];
    if (c.id != static_cast<int>(i))
      fail("component at index " + std::to_string(i) + " has id " + std::to_string(c.id));
    if (c.plane_id < 0 || c.plane_id >= static_cast<int>(planes.size())) {
      fail("component " + std::to_string(c.id) + " has unknown plane_id " +
           std::to_string(c.plane_id));
    }
    for (int sid : c.surface_ids) {
      if (!Surface(sid))
        fail("component " + std::to_string(c.id) + " names unknown surface " + std::to_string(sid));
    }
  }
  for (const auto& s : surfaces) {
    if (s.id <= 0 || s.id > 65535) fail("surface id " + std::to_string(s.id) + " out of range");
    if (s.component_id >= static_cast<int>(components.size()) ||
        s.plane_id >= static_cast<int>(planes.size())) {
      fail("surface " + std::to_string(s.id) + " names an unknown component or plane");
    }
  }
  for (size_t i = 0; i < rooms.size(); ++i) {
    const auto& r = rooms[i];
    if (r.id != static_cast<int>(i))
      fail("room at index " + std::to_string(i) + " has id " + std::to_string(r.id));
    for (int w : r.wall_ids) {
      if (w < 0 || w >= static_cast<int>(components.size())) {
        fail("room " + std::to_string(r.id) + " names unknown wall " + std::to_string(w));
      }
    }
  }
}

std::vector<std::pair<int, int>> ComponentPixelCounts(const GroundTruthScene& scene,
                                                      const Image<uint16_t>& instance) {
  const std::vector<int> to_comp = InstanceToComponent(scene);
  std::vector<int> counts(scene.components.size(), 0);
  for (uint16_t id : instance.data) {
    if (id == 0 || id >= to_comp.size()) continue;
    const int c = to_comp[id];
    if (c >= 0) ++counts[static_cast<size_t>(c)];
  }
  std::vector<std::pair<int, int>> out;
  for (size_t c = 0; c < counts.size(); ++c) {
    if (counts[c] > 0) out.emplace_back(static_cast<int>(c), counts[c]);
  }
  return out;
}

std::vector<VisibleComponent> VisibleComponents(const GroundTruthScene& scene,
                                                const Image<uint16_t>& instance,
                                                const Eigen::Isometry3d& T_world_camera,
                                                int min_pixels,
                                                const std::vector<std::string>& types) {
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  std::vector<VisibleComponent> out;
  for (const auto& [cid, pixels] : ComponentPixelCounts(scene, instance)) {
    if (pixels < min_pixels) continue;
    const GtComponent& comp = scene.components[static_cast<size_t>(cid)];
    if (!types.empty() && std::find(types.begin(), types.end(), comp.type) == types.end()) {
      continue;
    }
    VisibleComponent vc;
    vc.component_id = cid;
    vc.type = comp.type;
    vc.pixels = pixels;
    vc.curved = comp.curved;
    vc.plane_cam = scene.planes[static_cast<size_t>(comp.plane_id)]
                       .Transformed(T_camera_world)
                       .OrientedToward(Eigen::Vector3d::Zero());
    out.push_back(vc);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.pixels > b.pixels; });
  return out;
}

void PlaneMatchConfig::Validate() const {
  if (!(angle_tol_deg >= 0.0) || !(offset_tol_m >= 0.0) || min_pixels < 0) {
    throw std::invalid_argument("PlaneMatchConfig: tolerances and min_pixels must be >= 0");
  }
  if (!(min_overlap >= 0.0 && min_overlap <= 1.0)) {
    throw std::invalid_argument("PlaneMatchConfig: min_overlap must be in [0, 1]");
  }
}

FrameMatchResult MatchPlanesToGroundTruth(const GroundTruthScene& scene,
                                          const Image<uint16_t>& instance,
                                          const Eigen::Isometry3d& T_world_camera,
                                          const std::vector<DetectedPlane>& detected,
                                          const PlaneMatchConfig& config) {
  config.Validate();
  FrameMatchResult result;
  result.detected_to_component.assign(detected.size(), -1);
  const auto visible =
      VisibleComponents(scene, instance, T_world_camera, config.min_pixels, config.types);

  // Overlap needs, per detected plane, the count of inliers on each component.
  const std::vector<int> to_comp = InstanceToComponent(scene);
  std::vector<std::unordered_map<int, int>> inliers_on(detected.size());
  for (size_t k = 0; k < detected.size(); ++k) {
    for (int32_t px : detected[k].inlier_pixels) {
      if (px < 0 || static_cast<size_t>(px) >= instance.data.size()) continue;
      const uint16_t id = instance.data[static_cast<size_t>(px)];
      if (id == 0 || id >= to_comp.size() || to_comp[id] < 0) continue;
      ++inliers_on[k][to_comp[id]];
    }
  }
  std::vector<double> best_cost_for_plane(detected.size(), 1e300);

  for (const auto& vc : visible) {
    ComponentMatch m;
    m.gt = vc;
    double best_cost = 1e300;
    for (size_t k = 0; k < detected.size(); ++k) {
      const Plane p = detected[k].plane_cam.OrientedToward(Eigen::Vector3d::Zero());
      const double angle = p.AngleDeg(vc.plane_cam);
      const double offset = std::abs(p.d - vc.plane_cam.d);
      if (angle > config.angle_tol_deg || offset > config.offset_tol_m) continue;
      const size_t n_in = detected[k].inlier_pixels.size();
      const auto it = inliers_on[k].find(vc.component_id);
      const double overlap =
          n_in == 0 ? 0.0
                    : (it == inliers_on[k].end()
                           ? 0.0
                           : static_cast<double>(it->second) / static_cast<double>(n_in));
      if (config.min_overlap > 0.0 && overlap < config.min_overlap) continue;
      // Normalized distance in parameter space; ties broken by overlap.
      const double cost = angle / std::max(config.angle_tol_deg, 1e-9) +
                          offset / std::max(config.offset_tol_m, 1e-9) - 1e-3 * overlap;
      if (cost < best_cost) {
        best_cost = cost;
        m.detected_index = static_cast<int>(k);
        m.angle_deg = angle;
        m.offset_m = offset;
        m.overlap = overlap;
      }
    }
    if (m.detected_index >= 0) {
      ++result.matched;
      const size_t k = static_cast<size_t>(m.detected_index);
      if (best_cost < best_cost_for_plane[k]) {
        best_cost_for_plane[k] = best_cost;
        result.detected_to_component[k] = vc.component_id;
      }
    }
    ++result.visible;
    result.components.push_back(m);
  }
  return result;
}

}  // namespace strux::synth
