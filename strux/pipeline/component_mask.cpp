#include "strux/pipeline/component_mask.hpp"

#include <algorithm>

namespace strux::pipeline {

Image<uint16_t> ComponentMask(const pipeline::FrameResult& r) {
  Image<uint16_t> mask(r.width, r.height, 1, 0);
  // Each inlier stands for the stride x stride block of pixels it was sampled from.
  const int s = std::max(1, r.inlier_stride_px);
  for (size_t i = 0; i < r.components.size(); ++i) {
    const auto value = static_cast<uint16_t>(i + 1);
    for (const int pi : r.components[i].plane_indices) {
      if (pi < 0 || static_cast<size_t>(pi) >= r.planes.size()) continue;
      for (const int32_t p : r.planes[static_cast<size_t>(pi)].inlier_pixels) {
        if (p < 0 || static_cast<size_t>(p) >= mask.data.size()) continue;
        const int u0 = p % r.width, v0 = p / r.width;
        for (int v = v0; v < std::min(v0 + s, r.height); ++v)
          for (int u = u0; u < std::min(u0 + s, r.width); ++u) mask.at(u, v) = value;
      }
    }
    // Pixels that completion added (same stride grid).
    for (const int32_t p : r.components[i].completed_pixels) {
      if (p < 0 || static_cast<size_t>(p) >= mask.data.size()) continue;
      const int u0 = p % r.width, v0 = p / r.width;
      for (int v = v0; v < std::min(v0 + s, r.height); ++v)
        for (int u = u0; u < std::min(u0 + s, r.width); ++u) mask.at(u, v) = value;
    }
  }
  return mask;
}

}  // namespace strux::pipeline
