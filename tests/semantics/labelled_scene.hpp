#pragma once
/// \file labelled_scene.hpp
/// Test fixtures for the semantic / fusion / pipeline tests: an analytic kitchen (box room,
/// table, cupboard) rendered to depth plus an NYU40 label map from the per-pixel rect index, and
/// "ideal" geometric planes built from the rect index (independent of the plane detector).

#include <Eigen/Geometry>
#include <map>
#include <vector>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/random.hpp"
#include "strux/semantics/segmenter.hpp"
#include "tests/common/analytic_scene.hpp"

namespace strux::testing {

constexpr int kNyuWall = 1, kNyuFloor = 2, kNyuCabinet = 3, kNyuTable = 7, kNyuCeiling = 22;

/// A 5 x 4 x 2.7 m room with a table top at 0.75 m and a cupboard (front at x = 4.4) by the
/// x = 5 wall.
inline Scene KitchenScene() {
  Scene s = BoxRoom(5.0, 4.0, 2.7);
  AddBox(s, {2.3, 1.4, 0.0}, {3.3, 2.4, 0.75}, kNyuTable);
  AddBox(s, {4.4, 0.2, 0.0}, {5.0, 1.4, 0.9}, kNyuCabinet);
  return s;
}

/// A camera standing at 1.5 m in the room looking toward the table, the cupboard and x = 5.
inline Eigen::Isometry3d KitchenPose(double yaw_offset = 0.0, double x = 0.8) {
  const Eigen::Vector3d eye(x, 2.0, 1.5);
  const Eigen::Vector3d target(4.5, 2.0 - 1.6 * std::sin(yaw_offset) - 0.6, 0.6);
  return LookAt(eye, target);
}

/// One rendered frame with its labels.
struct LabelledFrame {
  RgbdFrame frame;
  semantics::LabelMap labels;
  std::vector<int> rect_index;
};

/// Renders `scene` and labels each pixel with its rect's label (0 where nothing is seen).
/// `label_noise` flips that fraction of pixels to a random NYU40 class (seeded).
inline LabelledFrame RenderLabelled(const Scene& scene, const PinholeCamera& cam,
                                    const Eigen::Isometry3d& T_world_camera, size_t index = 0,
                                    double label_noise = 0.0, bool posed = true) {
  LabelledFrame lf;
  Rendered r = Render(scene, cam, T_world_camera, true, static_cast<uint32_t>(index + 1));
  lf.frame.index = index;
  lf.frame.timestamp = 0.1 * static_cast<double>(index);
  lf.frame.color_name = std::to_string(index) + ".png";
  lf.frame.depth = r.depth;
  lf.frame.camera = cam;
  if (posed) lf.frame.T_world_camera = T_world_camera;
  lf.labels.labels = Image<uint16_t>(cam.width, cam.height, 1, 0);
  lf.labels.confidence = Image<float>(cam.width, cam.height, 1, 1.0f);
  Rng rng(index * 7 + 3);
  for (size_t i = 0; i < r.rect_index.size(); ++i) {
    if (r.rect_index[i] < 0) continue;
    int label = scene.rects[static_cast<size_t>(r.rect_index[i])].label;
    if (label_noise > 0.0 && rng.Uniform() < label_noise) {
      label = 1 + static_cast<int>(rng.Below(40));  // NYU40 ids 1..40
      lf.labels.confidence.data[i] = 0.4f;
    }
    lf.labels.labels.data[i] = static_cast<uint16_t>(label);
  }
  lf.rect_index = std::move(r.rect_index);
  return lf;
}

/// Ideal geometric planes: one per visible rect with at least `min_pixels` pixels, fitted to its
/// back-projected (noisy) points. Coplanar rects stay separate planes.
inline std::vector<DetectedPlane> PlanesFromRects(const LabelledFrame& lf, int min_pixels = 500) {
  std::map<int, std::pair<PlaneStats, std::vector<int32_t>>> by_rect;
  const int W = lf.frame.depth.width();
  for (size_t i = 0; i < lf.rect_index.size(); ++i) {
    if (lf.rect_index[i] < 0) continue;
    const double z = lf.frame.depth.MetresAt(i);
    if (z <= 0.0) continue;
    auto& e = by_rect[lf.rect_index[i]];
    e.first.Add(
        lf.frame.camera.Backproject(static_cast<double>(i % W), static_cast<double>(i / W), z));
    e.second.push_back(static_cast<int32_t>(i));
  }
  std::vector<DetectedPlane> planes;
  for (auto& [rect, e] : by_rect) {
    if (static_cast<int>(e.second.size()) < min_pixels) continue;
    auto dp = DetectedPlaneFromStats(e.first, e.second);
    if (!dp) continue;
    dp->id = static_cast<int>(planes.size());
    planes.push_back(std::move(*dp));
  }
  return planes;
}

/// The rect whose pixels make up most of `plane`'s inliers.
inline int RectOf(const LabelledFrame& lf, const DetectedPlane& plane) {
  std::map<int, int> votes;
  for (const int32_t p : plane.inlier_pixels) ++votes[lf.rect_index[static_cast<size_t>(p)]];
  int best = -1, best_n = 0;
  for (const auto& [r, n] : votes)
    if (n > best_n) best = r, best_n = n;
  return best;
}

}  // namespace strux::testing
