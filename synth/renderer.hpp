#pragma once
/// \file renderer.hpp
/// Ray-casting RGB-D renderer for SceneModel: colour with procedural textures and fixed
/// directional lighting, depth with a Kinect-like noise model, per-pixel class and surface id.
///
/// Acceleration: per frame, every surface facing the camera is clipped to the near plane and
/// projected; its screen bounding box (plus the lateral-jitter margin) is binned into 16 x 16
/// pixel tiles, and each pixel's ray is tested only against its tile's list. A second pass
/// re-casts only the depth rays whose lateral jitter crosses a surface boundary.
///
/// Depth noise (applied per pixel, in this order): lateral jitter (the depth sample is taken
/// along the ray through (u + du, v + dv), du, dv ~ N(0, lateral_sigma_px^2), clamped to 2 px),
/// dropout at grazing incidence (linear ramp of the probability from grazing_start_deg to
/// grazing_full_deg), random dropout, range limits, axial noise
/// sigma(z) = axial_a_m + axial_b_per_m * (z - axial_z0_m)^2, disparity quantisation (optional),
/// quantisation to the raw depth scale. Label and instance come from the surface that produced
/// the depth sample and are 0 exactly where depth is 0.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "synth/scene.hpp"

namespace strux::synth {

/// Kinect-like depth noise model.
struct DepthNoiseConfig {
  bool enabled = true;              ///< False: exact depth (still quantised to depth_scale).
  double axial_a_m = 0.0012;        ///< Axial sigma constant term, metres.
  double axial_b_per_m = 0.0019;    ///< Axial sigma quadratic coefficient, 1/metres.
  double axial_z0_m = 0.4;          ///< Depth of minimal axial sigma, metres.
  double lateral_sigma_px = 0.5;    ///< Lateral jitter of the depth sample, pixels.
  double disparity_step_px = 0.0;   ///< Disparity quantisation step, pixels (0 = off;
                                    ///< 0.125 = Kinect v1; adds to the axial sigma).
  double baseline_m = 0.075;        ///< Projector-camera baseline for disparity, metres.
  double dropout_prob = 0.003;      ///< Probability of a random missing pixel.
  double grazing_start_deg = 70.0;  ///< Incidence angle where grazing dropouts begin, degrees.
  double grazing_full_deg = 84.0;   ///< Incidence angle beyond which depth is always missing.
  double min_depth_m = 0.4;         ///< Nearest measurable depth, metres.
  double max_depth_m = 8.0;         ///< Farthest measurable depth, metres.

  /// Throws std::invalid_argument for negative sigmas, probabilities outside [0, 1] or bad ranges.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("enabled", self.enabled);
    v("axial_a_m", self.axial_a_m);
    v("axial_b_per_m", self.axial_b_per_m);
    v("axial_z0_m", self.axial_z0_m);
    v("lateral_sigma_px", self.lateral_sigma_px);
    v("disparity_step_px", self.disparity_step_px);
    v("baseline_m", self.baseline_m);
    v("dropout_prob", self.dropout_prob);
    v("grazing_start_deg", self.grazing_start_deg);
    v("grazing_full_deg", self.grazing_full_deg);
    v("min_depth_m", self.min_depth_m);
    v("max_depth_m", self.max_depth_m);
  }
  /// Axial sigma at depth z (metres), without disparity quantisation.
  double AxialSigmaM(double z_m) const {
    return axial_a_m + axial_b_per_m * (z_m - axial_z0_m) * (z_m - axial_z0_m);
  }
};

/// Renderer configuration.
struct RenderConfig {
  double fx = 525.0;            ///< Focal length x, pixels.
  double fy = 525.0;            ///< Focal length y, pixels.
  double cx = 319.5;            ///< Principal point x, pixels.
  double cy = 239.5;            ///< Principal point y, pixels.
  int width = 640;              ///< Image width, pixels.
  int height = 480;             ///< Image height, pixels.
  double depth_scale = 5000.0;  ///< Raw depth units per metre.
  bool render_color = true;     ///< False: skip texturing (colour image left empty).
  DepthNoiseConfig noise;       ///< Depth noise model.

  /// The intrinsics as a PinholeCamera.
  PinholeCamera Camera() const { return {fx, fy, cx, cy, width, height}; }
  /// Throws std::invalid_argument for bad intrinsics, a bad scale or a bad noise model.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("fx", self.fx);
    v("fy", self.fy);
    v("cx", self.cx);
    v("cy", self.cy);
    v("width", self.width);
    v("height", self.height);
    v("depth_scale", self.depth_scale);
    v("render_color", self.render_color);
    v("noise", self.noise);
  }
};

/// One rendered frame.
struct RenderedFrame {
  ColorImage color;                ///< RGB8 (empty when render_color is false).
  DepthImage depth;                ///< Raw depth at depth_scale; 0 = no measurement.
  Image<uint8_t> label;            ///< NYU40 class of the depth sample; 0 where depth is 0.
  Image<uint16_t> instance;        ///< Surface id of the depth sample; 0 where depth is 0.
  Image<uint16_t> color_instance;  ///< Surface seen by the colour pixel (glass included,
                                   ///< no dropouts); 0 where the ray hits nothing.
};

/// Ray-casting renderer for one scene. Keeps scratch buffers between frames, so use one instance
/// per thread.
class Renderer {
 public:
  /// Copies what it needs from `scene`; validates `config`.
  Renderer(const SceneModel& scene, const RenderConfig& config);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Renders the view from camera-to-world pose `T_world_camera` (metres). `frame_seed` drives
  /// the depth noise and colour sensor noise: the same seed and pose give the same bytes.
  RenderedFrame Render(const Eigen::Isometry3d& T_world_camera, uint64_t frame_seed);

  /// The configuration in use.
  const RenderConfig& config() const { return config_; }

  struct SurfaceData;  ///< Per-surface data (defined in the .cpp).

 private:
  RenderConfig config_;
  std::vector<SurfaceData> surfaces_;
  std::vector<float> noise_tex_;    ///< Tileable value-noise texture, kNoiseSize^2 in [0, 1].
  std::vector<float> gauss_table_;  ///< Standard normal variates for hashing.
  Eigen::Vector3d light_world_;
  std::vector<int> hit_scratch_;  ///< Per-pixel hit of the primary rays (reused per frame).
};

}  // namespace strux::synth
