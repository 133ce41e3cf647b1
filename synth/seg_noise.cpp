#include "synth/seg_noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "synth/random.hpp"

namespace strux::synth {

namespace {

constexpr uint8_t kWall = 1, kCeiling = 22, kCabinet = 3;

/// Chamfer distance (1, sqrt 2) in pixels to the nearest pixel where `seed` is true; two raster
/// passes over a padded copy so the inner loops have no border tests.
std::vector<float> DistanceTransform(const std::vector<uint8_t>& seed, int W, int H) {
  const float inf = 1e9f, diag = 1.4142f;
  const int P = W + 2;
  std::vector<float> d(static_cast<size_t>(P) * (H + 2), inf);
  for (int v = 0; v < H; ++v) {
    const uint8_t* s = &seed[static_cast<size_t>(v) * W];
    float* row = &d[static_cast<size_t>(v + 1) * P + 1];
    for (int u = 0; u < W; ++u) row[u] = s[u] ? 0.f : inf;
  }
  // Each pass: the previous row's candidates first (vectorizable), then the in-row sweep; the
  // result equals the classic one-sweep chamfer pass since min is order-independent.
  for (int v = 1; v <= H; ++v) {
    float* row = &d[static_cast<size_t>(v) * P];
    const float* up = row - P;
    for (int u = 1; u <= W; ++u) {
      row[u] =
          std::min(std::min(row[u], up[u] + 1.f), std::min(up[u - 1] + diag, up[u + 1] + diag));
    }
    for (int u = 1; u <= W; ++u) row[u] = std::min(row[u], row[u - 1] + 1.f);
  }
  for (int v = H; v >= 1; --v) {
    float* row = &d[static_cast<size_t>(v) * P];
    const float* dn = row + P;
    for (int u = 1; u <= W; ++u) {
      row[u] =
          std::min(std::min(row[u], dn[u] + 1.f), std::min(dn[u - 1] + diag, dn[u + 1] + diag));
    }
    for (int u = W; u >= 1; --u) row[u] = std::min(row[u], row[u + 1] + 1.f);
  }
  std::vector<float> out(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v) {
    std::copy_n(&d[static_cast<size_t>(v + 1) * P + 1], W, &out[static_cast<size_t>(v) * W]);
  }
  return out;
}

/// Pixels with a 4-neighbour of a different label.
std::vector<uint8_t> Boundaries(const std::vector<uint8_t>& lab, int W, int H) {
  std::vector<uint8_t> b(lab.size(), 0);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const uint8_t l = lab[i];
      if ((u + 1 < W && lab[i + 1] != l) || (v + 1 < H && lab[i + W] != l)) {
        b[i] = 1;
        if (u + 1 < W && lab[i + 1] != l) b[i + 1] = 1;
        if (v + 1 < H && lab[i + W] != l) b[i + W] = 1;
      }
    }
  }
  return b;
}

/// Smooth noise field in [-1, 1]: bilinear interpolation of random values on a `cell` grid.
class SmoothField {
 public:
  SmoothField(int W, int H, int cell, uint64_t seed) : cell_(cell), gw_(W / cell + 2) {
    Rng rng(seed);
    grid_.resize(static_cast<size_t>(gw_) * (H / cell + 2));
    for (auto& g : grid_) g = static_cast<float>(rng.Uniform(-1.0, 1.0));
  }
  float At(int u, int v) const {
    const float fu = static_cast<float>(u) / cell_, fv = static_cast<float>(v) / cell_;
    const int iu = static_cast<int>(fu), iv = static_cast<int>(fv);
    const float tu = fu - iu, tv = fv - iv;
    auto g = [&](int a, int b) { return grid_[static_cast<size_t>(b) * gw_ + a]; };
    return (g(iu, iv) * (1 - tu) + g(iu + 1, iv) * tu) * (1 - tv) +
           (g(iu, iv + 1) * (1 - tu) + g(iu + 1, iv + 1) * tu) * tv;
  }

 private:
  int cell_, gw_;
  std::vector<float> grid_;
};

uint8_t WrongClass(uint8_t truth, Rng& rng) {
  static const uint8_t kWallAlt[] = {8, 3, 9, 40};
  static const uint8_t kFloorAlt[] = {40, 7, 4};
  static const uint8_t kCabAlt[] = {1, 8, 40};
  static const uint8_t kTableAlt[] = {40, 3, 5};
  static const uint8_t kOtherAlt[] = {40, 3, 1};
  switch (truth) {
    case 1:
      return kWallAlt[rng.Index(4)];
    case 2:
      return kFloorAlt[rng.Index(3)];
    case 3:
      return kCabAlt[rng.Index(3)];
    case 7:
      return kTableAlt[rng.Index(3)];
    case 22:
      return 1;
    case 4:
      return rng.Index(2) ? 40 : 5;
    default:
      return kOtherAlt[rng.Index(3)];
  }
}

}  // namespace

SegNoiseParams SegNoiseParamsFor(SegNoiseLevel level) {
  switch (level) {
    case SegNoiseLevel::kNone:
      return {};
    case SegNoiseLevel::kLow:
      return {1, 1, 4, 0.1, 0.2, 10, 25};
    case SegNoiseLevel::kMedium:
      return {2, 3, 10, 0.3, 0.8, 15, 45};
    case SegNoiseLevel::kHigh:
      return {4, 6, 25, 0.6, 2.0, 20, 70};
  }
  return {};
}

SegPrediction SimulateSegmentation(const GroundTruthScene& scene,
                                   const Image<uint16_t>& color_instance, const SegNoiseParams& p,
                                   uint64_t seed, double time_s) {
  const int W = color_instance.width, H = color_instance.height;
  const size_t N = color_instance.pixels();
  int max_id = 0;
  for (const auto& s : scene.surfaces) max_id = std::max(max_id, s.id);
  std::vector<uint8_t> cls_of(static_cast<size_t>(max_id) + 1, 0);
  std::vector<uint8_t> vertical(static_cast<size_t>(max_id) + 1, 0);
  for (const auto& s : scene.surfaces) {
    cls_of[static_cast<size_t>(s.id)] = static_cast<uint8_t>(s.cls);
    vertical[static_cast<size_t>(s.id)] = std::abs(s.plane_world.normal.z()) < 0.2;
  }
  Rng rng(Hash64(seed, 0x5E6ull));
  std::vector<uint8_t> truth(N), conf_penalty(N, 0);
  for (size_t i = 0; i < N; ++i) {
    const uint16_t id = color_instance.data[i];
    truth[i] = id < cls_of.size() ? cls_of[id] : 0;
  }
  // (4) Cupboard fronts called wall (before shifting, per face, consistent for ~1 s).
  if (p.cabinet_as_wall_prob > 0) {
    const uint64_t block = static_cast<uint64_t>(std::floor(time_s));
    std::vector<int8_t> decision(cls_of.size(), -1);
    for (size_t i = 0; i < N; ++i) {
      const uint16_t id = color_instance.data[i];
      if (truth[i] != kCabinet || !vertical[id]) continue;
      if (decision[id] < 0) {
        const double u =
            static_cast<double>(Hash64(id, block * 131 + 7) >> 11) / 9007199254740992.0;
        decision[id] = u < p.cabinet_as_wall_prob ? 1 : 0;
      }
      if (decision[id]) {
        truth[i] = kWall;
        conf_penalty[i] = 110;
      }
    }
  }
  // (1) Global shift.
  const int sx = p.shift_px > 0 ? rng.Index(2 * p.shift_px + 1) - p.shift_px : 0;
  const int sy = p.shift_px > 0 ? rng.Index(2 * p.shift_px + 1) - p.shift_px : 0;
  std::vector<uint8_t> lab(N), pen(N);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t j =
          static_cast<size_t>(std::clamp(v + sy, 0, H - 1)) * W + std::clamp(u + sx, 0, W - 1);
      lab[static_cast<size_t>(v) * W + u] = truth[j];
      pen[static_cast<size_t>(v) * W + u] = conf_penalty[j];
    }
  }
  // (2) Wavy boundaries.
  if (p.boundary_band_px > 0) {
    const auto dist = DistanceTransform(Boundaries(lab, W, H), W, H);
    const SmoothField fu(W, H, 24, Hash64(seed, 1)), fv(W, H, 24, Hash64(seed, 2));
    std::vector<uint8_t> out = lab;
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const size_t i = static_cast<size_t>(v) * W + u;
        if (dist[i] > p.boundary_band_px) continue;
        const int du = static_cast<int>(std::lround(p.boundary_band_px * fu.At(u, v)));
        const int dv = static_cast<int>(std::lround(p.boundary_band_px * fv.At(u, v)));
        out[i] = lab[static_cast<size_t>(std::clamp(v + dv, 0, H - 1)) * W +
                     std::clamp(u + du, 0, W - 1)];
      }
    }
    lab.swap(out);
  }
  // (3) Ceiling/wall confusion near their common edge (one distance transform from the edge).
  if (p.ceiling_wall_band_px > 0) {
    std::vector<uint8_t> edge(N, 0);
    bool any = false;
    for (int v = 0; v + 1 < H; ++v) {
      for (int u = 0; u + 1 < W; ++u) {
        const size_t i = static_cast<size_t>(v) * W + u;
        const uint8_t a = lab[i];
        if (a != kWall && a != kCeiling) continue;
        const uint8_t other = a == kWall ? kCeiling : kWall;
        if (lab[i + 1] == other || lab[i + W] == other) {
          edge[i] = 1;
          any = true;
        }
      }
    }
    if (any) {
      const auto d_edge = DistanceTransform(edge, W, H);
      const SmoothField f(W, H, 32, Hash64(seed, 3));
      for (int v = 0; v < H; ++v) {
        for (int u = 0; u < W; ++u) {
          const size_t i = static_cast<size_t>(v) * W + u;
          if (lab[i] != kWall && lab[i] != kCeiling) continue;
          const float n = f.At(u, v);  // > 0: ceiling grows into the wall, < 0: the reverse
          if (d_edge[i] >= p.ceiling_wall_band_px * std::abs(n)) continue;
          if (lab[i] == kWall && n > 0) {
            lab[i] = kCeiling;
            pen[i] = 140;
          } else if (lab[i] == kCeiling && n < 0) {
            lab[i] = kWall;
            pen[i] = 140;
          }
        }
      }
    }
  }
  // (5) Wrong-class blobs (Poisson count).
  if (p.blobs_per_frame > 0) {
    int count = 0;
    for (double l = std::exp(-p.blobs_per_frame), prod = rng.Uniform(); prod > l;
         prod *= rng.Uniform())
      ++count;
    for (int b = 0; b < count; ++b) {
      const int cu = rng.Index(W), cv = rng.Index(H);
      const double r = rng.Uniform(p.blob_radius_min_px, p.blob_radius_max_px);
      const uint8_t base = lab[static_cast<size_t>(cv) * W + cu];
      if (base == 0) continue;
      const uint8_t wrong = WrongClass(base, rng);
      const double a1 = rng.Uniform(0, 6.3), a2 = rng.Uniform(0, 6.3), e = rng.Uniform(0.5, 1.0);
      const int R = static_cast<int>(std::ceil(r * 1.4));
      for (int v = std::max(0, cv - R); v < std::min(H, cv + R + 1); ++v) {
        for (int u = std::max(0, cu - R); u < std::min(W, cu + R + 1); ++u) {
          const double du = u - cu, dv = (v - cv) / e;
          const double th = std::atan2(dv, du);
          const double rr = r * (1.0 + 0.25 * std::sin(3 * th + a1) + 0.15 * std::sin(5 * th + a2));
          const double d = std::sqrt(du * du + dv * dv);
          const size_t i = static_cast<size_t>(v) * W + u;
          if (d > rr || lab[i] != base) continue;
          lab[i] = wrong;
          pen[i] = static_cast<uint8_t>(std::clamp(170.0 - 60.0 * d / rr, 90.0, 170.0));
        }
      }
    }
  }
  // Confidence: lower toward the predicted boundaries and inside confused regions.
  SegPrediction out;
  out.label = Image<uint8_t>(W, H, 1, 0);
  out.confidence = Image<uint8_t>(W, H, 1, 0);
  out.label.data = lab;
  const bool exact = p.shift_px == 0 && p.boundary_band_px == 0 && p.blobs_per_frame == 0 &&
                     p.ceiling_wall_band_px == 0 && p.cabinet_as_wall_prob == 0;
  const auto dist =
      exact ? std::vector<float>(N, 1e9f) : DistanceTransform(Boundaries(lab, W, H), W, H);
  const float scale = static_cast<float>(std::max(1, p.boundary_band_px + p.shift_px));
  std::array<float, 257> drop{};  // 150 exp(-d / scale) at d = k / 4 px
  for (size_t k = 0; k < drop.size(); ++k) drop[k] = 150.f * std::exp(-0.25f * k / scale);
  for (size_t i = 0; i < N; ++i) {
    if (lab[i] == 0) continue;
    float c = 255.f - drop[static_cast<size_t>(std::min(dist[i] * 4.f, 256.f))];
    if (pen[i] > 0) c = std::min(c, 255.f - pen[i]);
    if (!exact) c -= static_cast<float>(Hash64(seed, i) & 7);
    out.confidence.data[i] = static_cast<uint8_t>(std::clamp(c, 1.f, 255.f));
  }
  return out;
}

}  // namespace strux::synth
