#include "strux/components/fusion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace strux::components {

FusionResult Fuse(const std::vector<DetectedPlane>& planes,
                  const semantics::SemanticPlanesResult& semantic, int width, int height,
                  const FusionConfig& config) {
  FusionResult result;
  const auto& img = semantic.class_image;
  const bool has_img = !img.empty();
  if (has_img && (img.width != width || img.height != height)) {
    throw std::invalid_argument("Fuse: class image is " + std::to_string(img.width) + "x" +
                                std::to_string(img.height) + ", planes refer to " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  // Label histogram of each geometric plane's inliers (sampled): the pixel-overlap term.
  std::vector<std::array<double, 5>> label_fraction(planes.size());
  for (size_t i = 0; i < planes.size(); ++i) {
    std::array<double, 5> counts{};
    const auto& px = planes[i].inlier_pixels;
    const size_t step = std::max<size_t>(1, px.size() / config.max_overlap_samples);
    double total = 0.0;
    if (has_img) {
      for (size_t k = 0; k < px.size(); k += step) {
        const int32_t p = px[k];
        if (p < 0 || static_cast<size_t>(p) >= img.data.size()) continue;
        counts[std::min<size_t>(img.data[static_cast<size_t>(p)], 4)] += 1.0;
        total += 1.0;
      }
    }
    for (auto& c : counts) c = total > 0.0 ? c / total : 0.0;
    label_fraction[i] = counts;
  }
  // Score every pair that passes the gates.
  std::vector<FusionMatch> pairs;
  for (size_t i = 0; i < planes.size(); ++i) {
    for (size_t j = 0; j < semantic.planes.size(); ++j) {
      const auto& sp = semantic.planes[j];
      FusionMatch m;
      m.plane_index = static_cast<int>(i);
      m.semantic_index = static_cast<int>(j);
      m.overlap = label_fraction[i][static_cast<size_t>(sp.label)];
      m.angle_deg = planes[i].plane_cam.AngleDeg(sp.plane_cam);
      m.offset_m = std::abs(planes[i].plane_cam.d - sp.plane_cam.d);
      const double angle_gate =
          config.max_angle_deg + config.uncertainty_sigmas * sp.normal_std_deg;
      const double offset_gate = config.max_offset_m + config.uncertainty_sigmas * sp.offset_std_m;
      if (m.overlap < config.min_overlap || m.angle_deg > angle_gate || m.offset_m > offset_gate)
        continue;
      const double a = m.angle_deg / config.angle_scale_deg;
      const double o = m.offset_m / config.offset_scale_m;
      m.score = m.overlap * std::exp(-0.5 * a * a) * std::exp(-0.5 * o * o);
      if (m.score >= config.min_score) pairs.push_back(m);
    }
  }
  // One-to-one greedy assignment by decreasing support: score x inliers, the labelled pixels
  // that agree. By score alone a small fragment of a wall (all its few pixels labelled wall)
  // would take the wall's semantic plane from the wall itself (ties: lower indices first).
  auto support = [&](const FusionMatch& m) {
    return m.score *
           static_cast<double>(planes[static_cast<size_t>(m.plane_index)].inlier_pixels.size());
  };
  std::sort(pairs.begin(), pairs.end(), [&](const FusionMatch& a, const FusionMatch& b) {
    const double sa = support(a), sb = support(b);
    if (sa != sb) return sa > sb;
    if (a.plane_index != b.plane_index) return a.plane_index < b.plane_index;
    return a.semantic_index < b.semantic_index;
  });
  std::vector<int> match_of_plane(planes.size(), -1);
  std::vector<uint8_t> sem_used(semantic.planes.size(), 0);
  for (const auto& m : pairs) {
    if (match_of_plane[static_cast<size_t>(m.plane_index)] >= 0 ||
        sem_used[static_cast<size_t>(m.semantic_index)])
      continue;
    match_of_plane[static_cast<size_t>(m.plane_index)] = static_cast<int>(result.matches.size());
    sem_used[static_cast<size_t>(m.semantic_index)] = 1;
    result.matches.push_back(m);
  }
  // Fragments: a geometric plane left over whose best gated pair is a semantic plane already
  // taken is another piece of that surface (a wall split by occlusion); validate it too, the
  // coplanar merge in validation joins the pieces.
  if (config.accept_fragments) {
    for (const auto& m : pairs) {
      if (match_of_plane[static_cast<size_t>(m.plane_index)] >= 0) continue;
      match_of_plane[static_cast<size_t>(m.plane_index)] = static_cast<int>(result.matches.size());
      result.matches.push_back(m);
    }
  }
  for (size_t i = 0; i < planes.size(); ++i) {
    const int mi = match_of_plane[i];
    if (mi >= 0) {
      const auto& m = result.matches[static_cast<size_t>(mi)];
      result.validated.push_back({static_cast<int>(i),
                                  semantic.planes[static_cast<size_t>(m.semantic_index)].label,
                                  m.semantic_index, m.score});
    } else {
      // Keep the majority label so the reason log says what the segmentation saw there.
      const auto& f = label_fraction[i];
      const auto best = static_cast<size_t>(std::max_element(f.begin(), f.end()) - f.begin());
      const auto label = static_cast<SemanticClass>(best);
      // Most of it labelled as a non-building class (furniture): dangling, say so.
      const RejectReason why = label == SemanticClass::kOther ? RejectReason::kNotBuildingClass
                                                              : RejectReason::kNoSemanticMatch;
      result.rejected.push_back({static_cast<int>(i), planes[i].plane_cam, label, why});
    }
  }
  return result;
}

}  // namespace strux::components
