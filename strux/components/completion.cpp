#include "strux/components/completion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace strux::components {

CompletionResult CompleteComponents(const std::vector<DetectedPlane>& planes,
                                    const std::vector<Component>& components,
                                    const Image<uint8_t>& class_image, const DepthImage& depth,
                                    const PinholeCamera& camera, int stride_px,
                                    const CompletionConfig& config) {
  CompletionResult out;
  out.pixels.resize(components.size());
  if (class_image.empty() || components.empty() || !config.enabled) return out;
  const int W = depth.width(), H = depth.height();
  if (class_image.width != W || class_image.height != H) {
    throw std::invalid_argument("CompleteComponents: class image is " +
                                std::to_string(class_image.width) + "x" +
                                std::to_string(class_image.height) + ", depth " +
                                std::to_string(W) + "x" + std::to_string(H));
  }
  if (stride_px < 1) throw std::invalid_argument("CompleteComponents: stride_px must be >= 1");
  const int s = stride_px;
  const int gw = (W + s - 1) / s, gh = (H + s - 1) / s;
  // Pixels some geometric plane already claimed (any plane: a rejected cabinet front keeps its
  // pixels out of the wall behind it).
  std::vector<uint8_t> claimed(static_cast<size_t>(gw) * gh, 0);
  for (const auto& p : planes) {
    for (const int32_t px : p.inlier_pixels) {
      if (px < 0 || px >= W * H) continue;
      const int u = px % W, v = px / W;
      claimed[static_cast<size_t>(v / s) * gw + u / s] = 1;
    }
  }
  struct Cand {
    Eigen::Vector3f n;
    float d;
    uint8_t label;
  };
  std::vector<Cand> cand;
  cand.reserve(components.size());
  for (const auto& c : components) {
    cand.push_back({c.plane_cam.normal.cast<float>(), static_cast<float>(c.plane_cam.d),
                    static_cast<uint8_t>(c.label)});
  }
  const float s0 = static_cast<float>(config.noise_sigma0_m);
  const float s2 = static_cast<float>(config.noise_quadratic_per_m);
  const float z0 = static_cast<float>(config.noise_z0_m);
  const float k = static_cast<float>(config.sigma_factor);
  const float bmin = static_cast<float>(config.min_band_m);
  const float bmax = static_cast<float>(config.max_band_m);
  const float zmax = static_cast<float>(config.max_depth_m);
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const uint8_t* cls = class_image.data.data();
  for (int gv = 0; gv < gh; ++gv) {
    const int v = gv * s;
    const float yf = (static_cast<float>(v) - cy) / fy;
    for (int gu = 0; gu < gw; ++gu) {
      if (claimed[static_cast<size_t>(gv) * gw + gu]) continue;
      const int u = gu * s;
      const size_t i = static_cast<size_t>(v) * W + u;
      const uint8_t label = cls[i];
      if (label != static_cast<uint8_t>(SemanticClass::kWall) &&
          label != static_cast<uint8_t>(SemanticClass::kFloor))
        continue;
      const float z = depth.MetresAt(i);
      if (!(z > 0.0f && z <= zmax)) continue;
      const Eigen::Vector3f p((static_cast<float>(u) - cx) / fx * z, yf * z, z);
      const float dz = z - z0;
      const float band = std::clamp(k * (s0 + s2 * dz * dz), bmin, bmax);
      int best = -1;
      float best_r = 1.0f;  // residual / band
      for (size_t c = 0; c < cand.size(); ++c) {
        if (cand[c].label != label) continue;
        const float r = std::abs(cand[c].n.dot(p) + cand[c].d) / band;
        if (r <= best_r) {
          best_r = r;
          best = static_cast<int>(c);
        }
      }
      if (best >= 0) out.pixels[static_cast<size_t>(best)].push_back(static_cast<int32_t>(i));
    }
  }
  return out;
}

}  // namespace strux::components
