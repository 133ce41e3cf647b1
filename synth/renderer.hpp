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
/// quantisation to the raw depth scale. A systematic bias (DepthBiasConfig, off by default) is
/// added to the true depth of the (jittered) sample before the axial noise; it applies also
/// when the random noise is off. Label and instance come from the surface that produced
/// the depth sample and are 0 exactly where depth is 0.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/config.hpp"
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

/// Systematic (deterministic, range- and pixel-dependent) depth error of a Kinect-style
/// structured-light sensor, added to the true depth z before the random noise:
///   bias(z, x, y) = range_quad_per_m (z - range_z0_m)^2 + scale_error z
///                   + radial_per_tan2 (x^2 + y^2) z
/// with (x, y) = ((u - cx) / fx, (v - cy) / fy) the normalised image coordinates of the sample's
/// ray (tan of the angle off the optical axis, so the pattern is the same at every resolution
/// for the same field of view). Positive = measured farther than the surface. All zero = off.
/// Ground truth (scene.json, poses, label/ and instance/) stays the true geometry.
///
/// Magnitudes of the presets: Kinect v1's systematic depth error reaches a few centimetres at
/// 4-5 m and grows toward the image corners (Khoshelham & Elberink, "Accuracy and resolution of
/// Kinect depth data", Sensors 2012: errors of a few cm at 4-5 m; Herrera, Kannala & Heikkila,
/// "Joint depth and color camera calibration with distortion correction", PAMI 2012: a spatial
/// distortion pattern strongest at the image borders and growing with range; Teichman, Miller &
/// Thrun, "Unsupervised intrinsic calibration of depth sensors via SLAM", RSS 2013: depth
/// multipliers several percent off at the corners at range, the `strong` regime).
/// `kinect`: range 2 mm/m^2 about 1 m (1.8 cm at 4 m, 3.2 cm at 5 m) + radial 0.008 (1.4 cm
/// more at the corner of a 640x480, f = 525 image at 3 m, 2.3 cm at 5 m). `strong`: twice the
/// range term, three times the radial term and a 0.5 % scale error.
struct DepthBiasConfig {
  double range_quad_per_m = 0.0;  ///< Range term coefficient a of a (z - z0)^2, 1/metres (signed).
  double range_z0_m = 1.0;        ///< Depth z0 where the range term is zero, metres.
  double scale_error = 0.0;       ///< Linear scale error s of s z, dimensionless (signed).
  double radial_per_tan2 = 0.0;   ///< Radial coefficient k of k (x^2 + y^2) z, dimensionless
                                  ///< (signed; x, y normalised image coordinates).

  /// True when any term is non-zero.
  bool Any() const {
    return range_quad_per_m != 0.0 || scale_error != 0.0 || radial_per_tan2 != 0.0;
  }
  /// The bias at true depth z_m (metres) along the ray with normalised coordinates (x, y).
  double BiasM(double z_m, double x, double y) const {
    const double dz = z_m - range_z0_m;
    return range_quad_per_m * dz * dz + (scale_error + radial_per_tan2 * (x * x + y * y)) * z_m;
  }
  /// Throws std::invalid_argument naming the field for a non-finite or implausible value
  /// (|range_quad_per_m| <= 0.05, range_z0_m in [0, 10], |scale_error| <= 0.1,
  /// |radial_per_tan2| <= 0.5).
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("range_quad_per_m", self.range_quad_per_m);
    v("range_z0_m", self.range_z0_m);
    v("scale_error", self.scale_error);
    v("radial_per_tan2", self.radial_per_tan2);
  }
};

/// Named depth-bias settings (`strux synth --depth-bias`).
enum class DepthBiasPreset { kNone, kKinect, kStrong };

/// The DepthBiasConfig of `preset` (see DepthBiasConfig for the values and their sources).
DepthBiasConfig DepthBiasFor(DepthBiasPreset preset);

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
  DepthBiasConfig depth_bias;   ///< Systematic depth error (off by default; also with noise off).

  /// The intrinsics as a PinholeCamera.
  PinholeCamera Camera() const { return {fx, fy, cx, cy, width, height}; }
  /// Throws std::invalid_argument for bad intrinsics, a bad scale, noise model or bias.
  void Validate() const;
  /// Square-pixel intrinsics for a `width` x `height` image with horizontal field of view
  /// `hfov_deg` (degrees, in (0, 180)): fx = fy = (width / 2) / tan(hfov / 2), principal point at
  /// the image centre ((width - 1) / 2, (height - 1) / 2). The vertical field of view follows
  /// from the aspect ratio. 640x480 at 62.7264 deg gives the default 525 / 319.5 / 239.5.
  /// Throws std::invalid_argument for a bad size or angle.
  void SetHorizontalFov(int width_px, int height_px, double hfov_deg);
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
    v("depth_bias", self.depth_bias);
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

namespace strux {
template <>
struct EnumNames<synth::DepthBiasPreset> {
  static constexpr std::array<std::pair<synth::DepthBiasPreset, const char*>, 3> kTable{{
      {synth::DepthBiasPreset::kNone, "none"},
      {synth::DepthBiasPreset::kKinect, "kinect"},
      {synth::DepthBiasPreset::kStrong, "strong"},
  }};
};
}  // namespace strux
