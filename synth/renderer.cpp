#include "synth/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "synth/random.hpp"

namespace strux::synth {

namespace {

constexpr int kNoiseSize = 256;  // texels; power of two for wrapping
constexpr int kTile = 16;        // pixels
constexpr float kNear = 0.02f;   // metres; rays closer than this are ignored
constexpr float kJitterClampPx = 1.0f;
constexpr int kGaussTableSize = 1 << 16;

/// Per-frame, camera-frame data of one surface that faces the camera.
struct FrameSurface {
  Eigen::Vector3f n;  // normal, camera frame
  float d;            // offset, camera frame (> 0: camera on the front side)
  Eigen::Vector3f u;  // local axes, camera frame
  Eigen::Vector3f v;
  float u0, v0;         // u . origin, v . origin
  int index;            // into surfaces_
  Eigen::Vector3f rgb;  // base colour times the (constant) shading
};

struct Hit {
  int frame_surface = -1;
  float t = std::numeric_limits<float>::infinity();
  float s = 0.0f, q = 0.0f;
};

inline float Uniform16(uint64_t bits) {
  return static_cast<float>(bits & 0xFFFF) * (1.0f / 65536.0f);
}

}  // namespace

struct Renderer::SurfaceData {
  Eigen::Vector3d n_w, origin_w, u_w, v_w;
  double d_w = 0.0;
  bool is_rect = false;
  float su = 0, sv = 0;
  std::vector<Eigen::Vector2f> poly;
  // Coarse inside/outside/boundary mask for non-rectangular polygons (O(1) inside tests).
  float mask_u0 = 0, mask_v0 = 0, mask_cell = 0.05f;
  int mask_w = 0, mask_h = 0;
  std::vector<uint8_t> mask;  // 0 outside, 1 inside, 2 boundary (exact test)
  Material material = Material::kPaint;
  Eigen::Vector3f color = Eigen::Vector3f::Ones();
  bool glass = false;
  uint16_t id = 0;
  uint8_t nyu = 0;
  uint32_t tex_seed = 0;
  float tex_off_u = 0, tex_off_v = 0;
  std::vector<Eigen::Vector3d> polygon_w;

  bool ExactInside(float s, float q) const {
    bool inside = false;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const auto& a = poly[i];
      const auto& b = poly[j];
      if ((a.y() > q) != (b.y() > q) && s < (b.x() - a.x()) * (q - a.y()) / (b.y() - a.y()) + a.x())
        inside = !inside;
    }
    return inside;
  }
  bool Inside(float s, float q) const {
    constexpr float eps = 2e-5f;  // closes cracks where rectangles meet
    if (is_rect) return s >= -eps && s <= su + eps && q >= -eps && q <= sv + eps;
    const int i = static_cast<int>(std::floor((s - mask_u0) / mask_cell));
    const int j = static_cast<int>(std::floor((q - mask_v0) / mask_cell));
    if (i < 0 || j < 0 || i >= mask_w || j >= mask_h) return false;
    const uint8_t m = mask[static_cast<size_t>(j) * mask_w + i];
    return m == 1 || (m == 2 && ExactInside(s, q));
  }
};

void DepthNoiseConfig::Validate() const {
  auto fail = [](const std::string& w) { throw std::invalid_argument("DepthNoiseConfig: " + w); };
  if (axial_a_m < 0 || axial_b_per_m < 0 || lateral_sigma_px < 0 || disparity_step_px < 0)
    fail("sigmas and steps must be >= 0");
  if (!(baseline_m > 0)) fail("baseline_m must be > 0");
  if (!(dropout_prob >= 0 && dropout_prob <= 1)) fail("dropout_prob must be in [0, 1]");
  if (!(grazing_start_deg >= 0 && grazing_start_deg < grazing_full_deg && grazing_full_deg <= 90))
    fail("need 0 <= grazing_start_deg < grazing_full_deg <= 90");
  if (!(min_depth_m >= 0 && min_depth_m < max_depth_m)) fail("need 0 <= min_depth_m < max_depth_m");
}

void DepthBiasConfig::Validate() const {
  auto check = [](const char* name, double value, double lo, double hi) {
    if (!(std::isfinite(value) && value >= lo && value <= hi)) {
      throw std::invalid_argument("DepthBiasConfig: " + std::string(name) + " = " +
                                  std::to_string(value) + " is outside [" + std::to_string(lo) +
                                  ", " + std::to_string(hi) + "]");
    }
  };
  check("range_quad_per_m", range_quad_per_m, -0.05, 0.05);
  check("range_z0_m", range_z0_m, 0.0, 10.0);
  check("scale_error", scale_error, -0.1, 0.1);
  check("radial_per_tan2", radial_per_tan2, -0.5, 0.5);
}

DepthBiasConfig DepthBiasFor(DepthBiasPreset preset) {
  DepthBiasConfig b;
  switch (preset) {
    case DepthBiasPreset::kNone:
      break;
    case DepthBiasPreset::kKinect:
      b.range_quad_per_m = 0.002;
      b.radial_per_tan2 = 0.008;
      break;
    case DepthBiasPreset::kStrong:
      b.range_quad_per_m = 0.004;
      b.scale_error = 0.005;
      b.radial_per_tan2 = 0.024;
      break;
  }
  return b;
}

void RenderConfig::SetHorizontalFov(int width_px, int height_px, double hfov_deg) {
  if (width_px <= 0 || height_px <= 0)
    throw std::invalid_argument("RenderConfig: image size must be positive");
  if (!(hfov_deg > 0.0 && hfov_deg < 180.0))
    throw std::invalid_argument("RenderConfig: hfov_deg must be in (0, 180), got " +
                                std::to_string(hfov_deg));
  width = width_px;
  height = height_px;
  fx = fy = 0.5 * width_px / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  cx = 0.5 * (width_px - 1);
  cy = 0.5 * (height_px - 1);
}

void ColorNoiseConfig::Validate() const {
  auto check = [](const char* name, double value, double lo, double hi) {
    if (!(std::isfinite(value) && value >= lo && value <= hi)) {
      throw std::invalid_argument("ColorNoiseConfig: " + std::string(name) + " = " +
                                  std::to_string(value) + " is outside [" + std::to_string(lo) +
                                  ", " + std::to_string(hi) + "]");
    }
  };
  check("read_sigma", read_sigma, 0.0, 50.0);
  check("shot_gain", shot_gain, 0.0, 10.0);
  check("exposure_sigma", exposure_sigma, 0.0, 1.0);
  check("exposure_period_s", exposure_period_s, 0.1, 1000.0);
  check("blur_shutter", blur_shutter, 0.0, 1.0);
}

ColorNoiseConfig ColorNoiseFor(ImageNoisePreset preset) {
  ColorNoiseConfig c;
  switch (preset) {
    case ImageNoisePreset::kNone:
      break;
    case ImageNoisePreset::kRealistic:
      c.read_sigma = 2.0;
      c.shot_gain = 0.06;
      c.exposure_sigma = 0.08;
      c.blur_shutter = 0.4;
      break;
    case ImageNoisePreset::kStrong:
      c.read_sigma = 4.0;
      c.shot_gain = 0.15;
      c.exposure_sigma = 0.2;
      c.blur_shutter = 0.9;
      break;
  }
  return c;
}

double ExposureGainAt(const ColorNoiseConfig& config, uint64_t seed, double t_s) {
  if (config.exposure_sigma <= 0.0) return 1.0;
  Rng rng(Hash64(seed, 0xE4905ull));
  const double p0 = rng.Uniform(0, 2 * M_PI), p1 = rng.Uniform(0, 2 * M_PI);
  const double w = 2 * M_PI / config.exposure_period_s;
  const double signal = (std::sin(w * t_s + p0) + 0.5 * std::sin(2.7 * w * t_s + p1)) / 1.5;
  return std::exp(config.exposure_sigma * signal);
}

void RenderConfig::Validate() const {
  Camera().Validate();
  if (!(depth_scale > 0)) throw std::invalid_argument("RenderConfig: depth_scale must be > 0");
  if (noise.max_depth_m * depth_scale > 65534) {
    throw std::invalid_argument("RenderConfig: max_depth_m * depth_scale exceeds 16 bits");
  }
  noise.Validate();
  depth_bias.Validate();
  color_noise.Validate();
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

Renderer::Renderer(const SceneModel& scene, const RenderConfig& config) : config_(config) {
  config_.Validate();
  surfaces_.reserve(scene.surfaces.size());
  for (const auto& s : scene.surfaces) {
    SurfaceData sd;
    sd.n_w = s.gt.plane_world.normal;
    sd.d_w = s.gt.plane_world.d;
    sd.origin_w = s.origin;
    sd.u_w = s.axis_u;
    sd.v_w = s.axis_v;
    sd.is_rect = s.is_rect;
    sd.su = static_cast<float>(s.rect_size.x());
    sd.sv = static_cast<float>(s.rect_size.y());
    for (const auto& p : s.polygon_uv) sd.poly.push_back(p.cast<float>());
    sd.material = s.material;
    sd.color = s.color.cast<float>();
    sd.glass = s.glass;
    sd.id = static_cast<uint16_t>(s.gt.id);
    sd.nyu = static_cast<uint8_t>(s.gt.cls);
    sd.tex_seed = s.texture_seed;
    sd.tex_off_u = static_cast<float>(Hash64(s.texture_seed) % 4096) * 0.37f;
    sd.tex_off_v = static_cast<float>(Hash64(s.texture_seed + 1) % 4096) * 0.53f;
    sd.polygon_w = s.gt.polygon_world;
    if (!sd.is_rect) {
      Eigen::AlignedBox2f box;
      for (const auto& p : sd.poly) box.extend(p);
      sd.mask_u0 = box.min().x();
      sd.mask_v0 = box.min().y();
      sd.mask_w = static_cast<int>(std::ceil(box.sizes().x() / sd.mask_cell)) + 1;
      sd.mask_h = static_cast<int>(std::ceil(box.sizes().y() / sd.mask_cell)) + 1;
      sd.mask.assign(static_cast<size_t>(sd.mask_w) * sd.mask_h, 0);
      const float half_diag = sd.mask_cell * 0.7072f;
      for (int j = 0; j < sd.mask_h; ++j) {
        for (int i = 0; i < sd.mask_w; ++i) {
          const Eigen::Vector2f c(sd.mask_u0 + (i + 0.5f) * sd.mask_cell,
                                  sd.mask_v0 + (j + 0.5f) * sd.mask_cell);
          float dmin = std::numeric_limits<float>::infinity();
          for (size_t k = 0, l = sd.poly.size() - 1; k < sd.poly.size(); l = k++) {
            const Eigen::Vector2f a = sd.poly[l], ab = sd.poly[k] - sd.poly[l];
            const float tt =
                std::clamp((c - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12f), 0.f, 1.f);
            dmin = std::min(dmin, (c - (a + tt * ab)).norm());
          }
          sd.mask[static_cast<size_t>(j) * sd.mask_w + i] =
              dmin <= half_diag * 1.01f ? 2 : (sd.ExactInside(c.x(), c.y()) ? 1 : 0);
        }
      }
    }
    surfaces_.push_back(std::move(sd));
  }
  // Tileable multi-octave value noise.
  Rng rng(0x5EEDull);
  noise_tex_.assign(kNoiseSize * kNoiseSize, 0.0f);
  float amp = 0.5f, total = 0.0f;
  for (int period = 32; period >= 4; period /= 2) {
    const int cells = kNoiseSize / period;
    std::vector<float> lattice(static_cast<size_t>(cells) * cells);
    for (auto& x : lattice) x = static_cast<float>(rng.Uniform());
    for (int y = 0; y < kNoiseSize; ++y) {
      for (int x = 0; x < kNoiseSize; ++x) {
        const float fx = static_cast<float>(x) / period, fy = static_cast<float>(y) / period;
        const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
        float tx = fx - ix, ty = fy - iy;
        tx = tx * tx * (3 - 2 * tx);
        ty = ty * ty * (3 - 2 * ty);
        auto L = [&](int a, int b) {
          return lattice[static_cast<size_t>((b % cells) * cells + (a % cells))];
        };
        const float v = (L(ix, iy) * (1 - tx) + L(ix + 1, iy) * tx) * (1 - ty) +
                        (L(ix, iy + 1) * (1 - tx) + L(ix + 1, iy + 1) * tx) * ty;
        noise_tex_[static_cast<size_t>(y) * kNoiseSize + x] += amp * v;
      }
    }
    total += amp;
    amp *= 0.6f;
  }
  for (auto& x : noise_tex_) x /= total;
  gauss_table_.resize(kGaussTableSize);
  Rng grng(0x6A055ull);
  for (auto& g : gauss_table_) g = static_cast<float>(grng.Normal());
  light_world_ = Eigen::Vector3d(0.35, 0.55, 0.76).normalized();
}

namespace {

/// Bilinear lookup in the tileable noise texture; (x, y) in texels.
inline float NoiseAt(const std::vector<float>& tex, float x, float y) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx) & (kNoiseSize - 1),
            iy = static_cast<int>(fy) & (kNoiseSize - 1);
  const int ix1 = (ix + 1) & (kNoiseSize - 1), iy1 = (iy + 1) & (kNoiseSize - 1);
  const float tx = x - fx, ty = y - fy;
  const float* r0 = &tex[static_cast<size_t>(iy) * kNoiseSize];
  const float* r1 = &tex[static_cast<size_t>(iy1) * kNoiseSize];
  return (r0[ix] * (1 - tx) + r0[ix1] * tx) * (1 - ty) + (r1[ix] * (1 - tx) + r1[ix1] * tx) * ty;
}

/// sin(x) to ~1e-3 (parabolic approximation after range reduction); textures only.
inline float FastSin(float x) {
  constexpr float kInv2Pi = 0.15915494f;
  x -= 6.2831853f * std::floor(x * kInv2Pi + 0.5f);  // [-pi, pi]
  const float y = 1.2732395f * x - 0.40528473f * x * std::abs(x);
  return 0.225f * (y * std::abs(y) - y) + y;
}

}  // namespace

RenderedFrame Renderer::Render(const Eigen::Isometry3d& T_world_camera, uint64_t frame_seed,
                               const FramePhotometry& photometry) {
  const RenderConfig& c = config_;
  const int W = c.width, H = c.height;
  const size_t N = static_cast<size_t>(W) * H;
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  const Eigen::Matrix3d R = T_cw.linear();

  // 1. Camera-frame surfaces facing the camera, binned into tiles by their projected bounds.
  const int tiles_x = (W + kTile - 1) / kTile, tiles_y = (H + kTile - 1) / kTile;
  std::vector<std::vector<int>> tiles(static_cast<size_t>(tiles_x) * tiles_y);
  std::vector<FrameSurface> fs;
  fs.reserve(surfaces_.size());
  const float margin = c.noise.enabled ? kJitterClampPx + 1.5f : 1.5f;
  std::vector<Eigen::Vector3d> poly_c, clipped;
  for (size_t i = 0; i < surfaces_.size(); ++i) {
    const SurfaceData& s = surfaces_[i];
    const Eigen::Vector3d n_c = R * s.n_w;
    // Plane::Transformed: d_b = d - n_b . t_b_a.
    const double d_cam = s.d_w - n_c.dot(T_cw.translation());
    if (d_cam <= 1e-6) continue;  // camera behind (or on) this one-sided surface
    poly_c.clear();
    for (const auto& p : s.polygon_w) poly_c.push_back(T_cw * p);
    // Clip against z >= kNear (Sutherland-Hodgman, one plane).
    clipped.clear();
    for (size_t k = 0; k < poly_c.size(); ++k) {
      const Eigen::Vector3d& a = poly_c[k];
      const Eigen::Vector3d& b = poly_c[(k + 1) % poly_c.size()];
      const bool ina = a.z() >= kNear, inb = b.z() >= kNear;
      if (ina) clipped.push_back(a);
      if (ina != inb) clipped.push_back(a + (b - a) * ((kNear - a.z()) / (b.z() - a.z())));
    }
    if (clipped.size() < 3) continue;
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
    for (const auto& p : clipped) {
      const double u = c.fx * p.x() / p.z() + c.cx, v = c.fy * p.y() / p.z() + c.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    umin -= margin;
    vmin -= margin;
    umax += margin;
    vmax += margin;
    if (umax < 0 || vmax < 0 || umin > W - 1 || vmin > H - 1) continue;
    FrameSurface f;
    f.n = n_c.cast<float>();
    f.d = static_cast<float>(d_cam);
    const Eigen::Vector3d u_c = R * s.u_w, v_c = R * s.v_w;
    const Eigen::Vector3d o_c = T_cw * s.origin_w;
    f.u = u_c.cast<float>();
    f.v = v_c.cast<float>();
    f.u0 = static_cast<float>(u_c.dot(o_c));
    f.v0 = static_cast<float>(v_c.dot(o_c));
    f.index = static_cast<int>(i);
    const double shade = 0.72 + 0.33 * std::max(0.0, s.n_w.dot(light_world_)) +
                         0.06 * s.n_w.z();  // floors a little brighter than ceilings
    f.rgb = s.color * static_cast<float>(shade);
    const int fi = static_cast<int>(fs.size());
    fs.push_back(f);
    const int tx0 = std::max(0, static_cast<int>(std::floor(umin)) / kTile);
    const int tx1 =
        std::min(tiles_x - 1, static_cast<int>(std::floor(std::min(umax, W - 1.0))) / kTile);
    const int ty0 = std::max(0, static_cast<int>(std::floor(vmin)) / kTile);
    const int ty1 =
        std::min(tiles_y - 1, static_cast<int>(std::floor(std::min(vmax, H - 1.0))) / kTile);
    for (int ty = ty0; ty <= ty1; ++ty) {
      for (int tx = tx0; tx <= tx1; ++tx)
        tiles[static_cast<size_t>(ty) * tiles_x + tx].push_back(fi);
    }
  }

  const float inv_fx = static_cast<float>(1.0 / c.fx), inv_fy = static_cast<float>(1.0 / c.fy);
  const float cxf = static_cast<float>(c.cx), cyf = static_cast<float>(c.cy);
  auto cast = [&](const std::vector<int>& cand, float x, float y) {
    Hit h;
    for (int fi : cand) {
      const FrameSurface& f = fs[static_cast<size_t>(fi)];
      const float den = f.n.x() * x + f.n.y() * y + f.n.z();
      if (den >= -1e-7f) continue;
      const float t = -f.d / den;
      if (t >= h.t || t < kNear) continue;
      const float s = t * (f.u.x() * x + f.u.y() * y + f.u.z()) - f.u0;
      const float q = t * (f.v.x() * x + f.v.y() * y + f.v.z()) - f.v0;
      if (!surfaces_[static_cast<size_t>(f.index)].Inside(s, q)) continue;
      h.frame_surface = fi;
      h.t = t;
      h.s = s;
      h.q = q;
    }
    return h;
  };

  RenderedFrame out;
  out.depth.depth_scale = c.depth_scale;
  out.depth.raw = Image<uint16_t>(W, H, 1, 0);
  out.label = Image<uint8_t>(W, H, 1, 0);
  out.instance = Image<uint16_t>(W, H, 1, 0);
  out.color_instance = Image<uint16_t>(W, H, 1, 0);
  if (c.render_color) out.color = ColorImage(W, H, 3, 0);
  std::vector<int>& hit_fs = hit_scratch_;  // reused: no page faults per frame
  hit_fs.assign(N, -1);
  // The photometric model needs the whole linear image first (motion blur); off, the colour is
  // quantised per pixel as it is shaded.
  const bool photometric =
      c.render_color && (c.color_noise.Any() || photometry.exposure_gain != 1.0);
  if (photometric) {
    rgb_scratch_.resize(N);
    t_scratch_.assign(N, std::numeric_limits<float>::infinity());
  }

  // 2. Primary rays through the pixel centres: colour and the per-pixel visible surface.
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const auto& cand = tiles[static_cast<size_t>(ty) * tiles_x + tx];
      const int u1 = std::min(W, (tx + 1) * kTile), v1 = std::min(H, (ty + 1) * kTile);
      for (int v = ty * kTile; v < v1; ++v) {
        const float y = (v - cyf) * inv_fy;
        for (int u = tx * kTile; u < u1; ++u) {
          const float x = (u - cxf) * inv_fx;
          const Hit h = cand.empty() ? Hit{} : cast(cand, x, y);
          const size_t idx = static_cast<size_t>(v) * W + u;
          hit_fs[idx] = h.frame_surface;
          if (photometric) t_scratch_[idx] = h.t;
          if (h.frame_surface >= 0) {
            out.color_instance.data[idx] =
                surfaces_[static_cast<size_t>(fs[h.frame_surface].index)].id;
          }
          if (!c.render_color) continue;
          Eigen::Vector3f rgb(0.08f, 0.08f, 0.10f);
          if (h.frame_surface >= 0) {
            const FrameSurface& f = fs[static_cast<size_t>(h.frame_surface)];
            const SurfaceData& sd = surfaces_[static_cast<size_t>(f.index)];
            const float su = h.s + sd.tex_off_u, sq = h.q + sd.tex_off_v;
            float k = 1.0f;
            switch (sd.material) {
              case Material::kPaint:
                k = 0.62f + 0.28f * NoiseAt(noise_tex_, su * 40.f, sq * 40.f) +
                    0.10f * NoiseAt(noise_tex_, su * 170.f, sq * 170.f);
                break;
              case Material::kTiles: {
                const float a = h.s / 0.3f, b = h.q / 0.3f;
                const float fa = a - std::floor(a), fb = b - std::floor(b);
                if (fa < 0.035f || fb < 0.035f) {
                  k = 0.55f;
                } else {
                  const uint64_t th =
                      Hash64(static_cast<uint64_t>(static_cast<int64_t>(std::floor(a)) * 73856093) ^
                             static_cast<uint64_t>(static_cast<int64_t>(std::floor(b)) * 19349663) ^
                             sd.tex_seed);
                  k = (0.86f + 0.2f * Uniform16(th)) *
                      (0.9f + 0.15f * NoiseAt(noise_tex_, su * 90.f, sq * 90.f));
                }
                break;
              }
              case Material::kWood: {
                const float plank = std::floor(h.q / 0.14f);
                const float fq = h.q / 0.14f - plank;
                const float g = FastSin(
                    su * 22.f + 7.f * NoiseAt(noise_tex_, su * 12.f, sq * 60.f + plank * 17.f));
                k = 0.78f + 0.10f * g +
                    0.18f * Uniform16(Hash64(static_cast<uint64_t>(static_cast<int64_t>(plank)) ^
                                             sd.tex_seed));
                if (fq < 0.03f) k *= 0.6f;
                break;
              }
              case Material::kPlain:
                k = 0.96f + 0.05f * NoiseAt(noise_tex_, su * 25.f, sq * 25.f);
                break;
              case Material::kGlass:
                k = 1.0f;
                break;
            }
            rgb = sd.glass ? Eigen::Vector3f(0.62f, 0.74f, 0.86f) * (0.85f + 0.15f * (1.f - y))
                           : Eigen::Vector3f(f.rgb * k);
          }
          if (photometric) {
            rgb_scratch_[idx] = rgb;
            continue;
          }
          const uint64_t nh = Hash64(frame_seed ^ 0xC0104ull, idx);
          uint8_t* px = &out.color.data[idx * 3];
          for (int ch = 0; ch < 3; ++ch) {
            const float noise =
                (static_cast<float>((nh >> (ch * 8)) & 0xFF) - 127.5f) * (2.0f / 255.f);
            px[ch] = static_cast<uint8_t>(std::clamp(rgb[ch] * 255.f + noise, 0.f, 255.f));
          }
        }
      }
    }
  }

  if (photometric) ApplyColorNoise(T_world_camera, frame_seed, photometry, &out);

  // 3. Depth samples: lateral jitter (re-cast only across surface boundaries), then the noise.
  const DepthNoiseConfig& nz = c.noise;
  const float cos_start = static_cast<float>(std::cos(nz.grazing_start_deg * M_PI / 180.0));
  const float cos_full = static_cast<float>(std::cos(nz.grazing_full_deg * M_PI / 180.0));
  const float fb = static_cast<float>(c.fx * nz.baseline_m);
  const float lat = static_cast<float>(nz.lateral_sigma_px);
  const DepthBiasConfig& bias = c.depth_bias;
  const bool bias_on = bias.Any();
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t idx = static_cast<size_t>(v) * W + u;
      const uint64_t h1 = Hash64(frame_seed, idx);
      float du = 0, dv = 0;
      if (nz.enabled && lat > 0) {
        du = std::clamp(lat * gauss_table_[h1 & 0xFFFF], -kJitterClampPx, kJitterClampPx);
        dv = std::clamp(lat * gauss_table_[(h1 >> 16) & 0xFFFF], -kJitterClampPx, kJitterClampPx);
      }
      const float x = (u + du - cxf) * inv_fx, y = (v + dv - cyf) * inv_fy;
      const int s0 = hit_fs[idx];
      bool uniform = true;
      if (du != 0 || dv != 0) {
        for (int dy = -1; dy <= 1 && uniform; ++dy) {
          const int vv = std::clamp(v + dy, 0, H - 1);
          for (int dx = -1; dx <= 1; ++dx) {
            const int uu = std::clamp(u + dx, 0, W - 1);
            if (hit_fs[static_cast<size_t>(vv) * W + uu] != s0) {
              uniform = false;
              break;
            }
          }
        }
      }
      Hit h;
      if (uniform) {
        if (s0 < 0) continue;
        const FrameSurface& f = fs[static_cast<size_t>(s0)];
        const float den = f.n.x() * x + f.n.y() * y + f.n.z();
        if (den >= -1e-7f) continue;
        h.frame_surface = s0;
        h.t = -f.d / den;
      } else {
        const int tx = std::clamp(static_cast<int>(u + du + 0.5f), 0, W - 1) / kTile;
        const int ty = std::clamp(static_cast<int>(v + dv + 0.5f), 0, H - 1) / kTile;
        h = cast(tiles[static_cast<size_t>(ty) * tiles_x + tx], x, y);
        if (h.frame_surface < 0) continue;
      }
      const FrameSurface& f = fs[static_cast<size_t>(h.frame_surface)];
      const SurfaceData& sd = surfaces_[static_cast<size_t>(f.index)];
      if (sd.glass) continue;  // glass returns no depth
      double z = h.t;
      if (bias_on) z += bias.BiasM(z, x, y);
      if (nz.enabled) {
        const uint64_t h2 = Hash64(h1);
        const float cos_inc =
            -(f.n.x() * x + f.n.y() * y + f.n.z()) / std::sqrt(x * x + y * y + 1.f);
        const float p_graze = std::clamp((cos_start - cos_inc) / (cos_start - cos_full), 0.f, 1.f);
        if (Uniform16(h2) < p_graze) continue;
        if (Uniform16(h2 >> 16) * 1.0f + Uniform16(h2 >> 32) * (1.0f / 65536.f) <
            static_cast<float>(nz.dropout_prob))
          continue;
        z += nz.AxialSigmaM(z) * gauss_table_[(h1 >> 32) & 0xFFFF];
        if (nz.disparity_step_px > 0) {
          const double disp = fb / z;
          z = fb / (std::max(1.0, std::round(disp / nz.disparity_step_px)) * nz.disparity_step_px);
        }
      }
      if (z < nz.min_depth_m || z > nz.max_depth_m) continue;
      const long raw = static_cast<long>(z * c.depth_scale + 0.5);  // z > 0: round half up
      if (raw <= 0 || raw >= 65535) continue;
      out.depth.raw.data[idx] = static_cast<uint16_t>(raw);
      out.label.data[idx] = sd.nyu;
      out.instance.data[idx] = sd.id;
    }
  }
  return out;
}

namespace {

/// Bilinear sample of the linear image `img` (W x H) at (x, y) pixels, clamped to the borders.
Eigen::Vector3f SampleBilinear(const std::vector<Eigen::Vector3f>& img, int W, int H, float x,
                               float y) {
  x = std::clamp(x, 0.f, static_cast<float>(W - 1));
  y = std::clamp(y, 0.f, static_cast<float>(H - 1));
  const int x0 = std::min(static_cast<int>(x), W - 2 < 0 ? 0 : W - 2);
  const int y0 = std::min(static_cast<int>(y), H - 2 < 0 ? 0 : H - 2);
  const int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
  const float tx = x - x0, ty = y - y0;
  auto at = [&](int u, int v) { return img[static_cast<size_t>(v) * W + u]; };
  return (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) +
         (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
}

/// Motion blur of the sharp linear image `sharp`: every pixel averages the image along its own
/// image motion between the previous pose and this one (from its depth along the ray `t`, or
/// the rotation alone where the ray hits nothing), over `shutter` of the frame interval centred
/// on the frame time; at most 24 samples per pixel.
std::vector<Eigen::Vector3f> MotionBlur(const std::vector<Eigen::Vector3f>& sharp,
                                        const std::vector<float>& t, const RenderConfig& c,
                                        const Eigen::Isometry3d& T_world_camera,
                                        const Eigen::Isometry3d& T_world_previous, double shutter) {
  const int W = c.width, H = c.height;
  const Eigen::Isometry3f T_pc = (T_world_previous.inverse() * T_world_camera).cast<float>();
  const Eigen::Matrix3f R = T_pc.linear();
  const Eigen::Vector3f tr = T_pc.translation();
  const float fx = static_cast<float>(c.fx), fy = static_cast<float>(c.fy);
  const float cx = static_cast<float>(c.cx), cy = static_cast<float>(c.cy);
  const float b = static_cast<float>(shutter);
  std::vector<Eigen::Vector3f> out(sharp.size());
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t idx = static_cast<size_t>(v) * W + u;
      const Eigen::Vector3f ray((u - cx) / fx, (v - cy) / fy, 1.f);
      const Eigen::Vector3f q = std::isfinite(t[idx]) ? Eigen::Vector3f(R * (t[idx] * ray) + tr)
                                                      : Eigen::Vector3f(R * ray);
      if (q.z() <= 1e-3f) {
        out[idx] = sharp[idx];
        continue;
      }
      // Image motion over one frame interval: from the previous position to this one.
      const float du = u - (fx * q.x() / q.z() + cx), dv = v - (fy * q.y() / q.z() + cy);
      const float len = b * std::sqrt(du * du + dv * dv);
      const int n = std::clamp(static_cast<int>(std::ceil(len)), 1, 24);
      if (n == 1) {
        out[idx] = sharp[idx];
        continue;
      }
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int k = 0; k < n; ++k) {
        const float s = b * ((k + 0.5f) / n - 0.5f);
        sum += SampleBilinear(sharp, W, H, u + s * du, v + s * dv);
      }
      out[idx] = sum / static_cast<float>(n);
    }
  }
  return out;
}

}  // namespace

void Renderer::ApplyColorNoise(const Eigen::Isometry3d& T_world_camera, uint64_t frame_seed,
                               const FramePhotometry& photometry, RenderedFrame* out) {
  const ColorNoiseConfig& cn = config_.color_noise;
  std::vector<Eigen::Vector3f> blurred;
  const std::vector<Eigen::Vector3f>* src = &rgb_scratch_;
  if (cn.blur_shutter > 0.0 && photometry.has_previous) {
    blurred = MotionBlur(rgb_scratch_, t_scratch_, config_, T_world_camera,
                         photometry.T_world_previous, cn.blur_shutter);
    src = &blurred;
  }
  const float gain = static_cast<float>(photometry.exposure_gain) * 255.f;
  const float read2 = static_cast<float>(cn.read_sigma * cn.read_sigma);
  const float shot = static_cast<float>(cn.shot_gain);
  for (size_t idx = 0; idx < src->size(); ++idx) {
    const Eigen::Vector3f level = (*src)[idx] * gain;
    // The renderer's +-1 level dither, then the sensor noise from the Gaussian table.
    const uint64_t nh = Hash64(frame_seed ^ 0xC0104ull, idx);
    const uint64_t gh = Hash64(frame_seed ^ 0xC0105ull, idx);
    uint8_t* px = &out->color.data[idx * 3];
    for (int ch = 0; ch < 3; ++ch) {
      const float dither = (static_cast<float>((nh >> (ch * 8)) & 0xFF) - 127.5f) * (2.0f / 255.f);
      const float sigma = std::sqrt(read2 + shot * std::max(level[ch], 0.f));
      const float g = gauss_table_[(gh >> (ch * 16)) & 0xFFFF];
      px[ch] = static_cast<uint8_t>(std::clamp(level[ch] + dither + sigma * g, 0.f, 255.f));
    }
  }
}

}  // namespace strux::synth
