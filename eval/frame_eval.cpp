#include "eval/frame_eval.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace strux::eval {

Counts EvaluateFrame(const std::vector<GtView>& gt, const Image<int>& gt_components,
                     const std::vector<DetectionView>& detections,
                     const Image<uint16_t>& detection_mask, const FrameEvalConfig& config) {
  if (gt_components.width != detection_mask.width ||
      gt_components.height != detection_mask.height) {
    throw std::invalid_argument(
        "EvaluateFrame: ground-truth image is " + std::to_string(gt_components.width) + "x" +
        std::to_string(gt_components.height) + ", detection mask " +
        std::to_string(detection_mask.width) + "x" + std::to_string(detection_mask.height));
  }
  // Pixel intersections (mask id, component id) in one pass.
  std::map<std::pair<int, int>, int> inter;
  std::map<int, int> mask_pixels;
  for (size_t i = 0; i < detection_mask.data.size(); ++i) {
    const int m = detection_mask.data[i];
    const int c = gt_components.data[i];
    if (m > 0) ++mask_pixels[m];
    if (m > 0 && c >= 0) ++inter[{m, c}];
  }
  // Don't-care components: too small to be reasonably visible, or facets of curved walls.
  const double image_pixels = static_cast<double>(detection_mask.data.size());
  const double min_pixels = std::max(static_cast<double>(config.min_visible_pixels),
                                     config.min_visible_fraction * image_pixels);
  std::vector<int> dont_care(gt.size(), 0);
  for (size_t g = 0; g < gt.size(); ++g) dont_care[g] = gt[g].curved || gt[g].pixels < min_pixels;
  struct Pair {
    size_t det, gt;
    double coverage;
  };
  std::vector<Pair> pairs;
  for (size_t d = 0; d < detections.size(); ++d) {
    for (size_t g = 0; g < gt.size(); ++g) {
      const auto& det = detections[d];
      const auto& comp = gt[g];
      if (det.label != comp.label || comp.pixels <= 0) continue;
      if (det.plane_cam.AngleDeg(comp.plane_cam) > config.angle_tol_deg) continue;
      if (std::abs(det.plane_cam.d - comp.plane_cam.d) > config.offset_tol_m) continue;
      const auto it = inter.find({det.mask_id, comp.component_id});
      const double cov = it == inter.end() ? 0.0 : static_cast<double>(it->second) / comp.pixels;
      if (cov < config.min_coverage) continue;
      pairs.push_back({d, g, cov});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.coverage != b.coverage) return a.coverage > b.coverage;
    return a.det != b.det ? a.det < b.det : a.gt < b.gt;
  });
  std::vector<int> gt_taken(gt.size(), 0);
  std::vector<int> det_credit(detections.size(), 0), det_dontcare(detections.size(), 0);
  // A detection matching an evaluated component that another detection already took is a
  // duplicate: a false positive unless it is credited with another component.
  std::vector<int> det_duplicate(detections.size(), 0);
  for (const Pair& p : pairs) {
    if (dont_care[p.gt]) {
      det_dontcare[p.det] = 1;
      continue;
    }
    if (gt_taken[p.gt]) {
      det_duplicate[p.det] = 1;
      continue;
    }
    gt_taken[p.gt] = 1;
    det_credit[p.det] = 1;
  }
  Counts c;
  for (size_t g = 0; g < gt.size(); ++g) {
    if (dont_care[g]) continue;
    ++c.visible;
    (gt_taken[g] ? c.tp : c.fn)++;
  }
  // Detections lying mostly on curved facets: no plane test applies there.
  for (size_t d = 0; d < detections.size(); ++d) {
    if (det_credit[d] || det_dontcare[d] || det_duplicate[d]) continue;
    const auto mp = mask_pixels.find(detections[d].mask_id);
    if (mp == mask_pixels.end()) continue;
    long on_curved = 0;
    for (size_t g = 0; g < gt.size(); ++g) {
      if (!gt[g].curved) continue;
      const auto it = inter.find({detections[d].mask_id, gt[g].component_id});
      if (it != inter.end()) on_curved += it->second;
    }
    if (on_curved >= config.dont_care_mask_fraction * mp->second) det_dontcare[d] = 1;
  }
  for (size_t d = 0; d < detections.size(); ++d) {
    if (det_credit[d])
      ++c.tp_det;
    else if (det_duplicate[d])
      ++c.fp;
    else if (det_dontcare[d])
      ++c.ignored;
    else
      ++c.fp;
  }
  return c;
}

}  // namespace strux::eval
