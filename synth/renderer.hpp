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

/// Photometric model of the colour camera, applied in this order: motion blur (the sharp image
/// averaged along each pixel's image motion over the shutter time; needs the previous pose),
/// exposure gain (FramePhotometry::exposure_gain, see ExposureGainAt), then Gaussian sensor
/// noise of variance read_sigma^2 + shot_gain * level per pixel and channel, then quantisation.
/// All zero (the default) keeps the renderer's output as before: colour with a +-1 level dither
/// only.
struct ColorNoiseConfig {
  double read_sigma = 0.0;         ///< Read noise sigma, 8-bit levels.
  double shot_gain = 0.0;          ///< Shot noise: variance += shot_gain * level, levels.
  double exposure_sigma = 0.0;     ///< Auto-exposure changes: log gain amplitude (0.1 ~ +-10 %).
  double exposure_period_s = 7.0;  ///< Typical period of the exposure changes, seconds.
  double blur_shutter = 0.0;       ///< Motion blur: shutter time / frame interval (0..1; 0 = off).

  /// True when any photometric effect is on.
  bool Any() const {
    return read_sigma > 0.0 || shot_gain > 0.0 || exposure_sigma > 0.0 || blur_shutter > 0.0;
  }
  /// Throws std::invalid_argument naming the field for a negative or implausible value
  /// (read_sigma <= 50, shot_gain <= 10, exposure_sigma <= 1, exposure_period_s > 0,
  /// blur_shutter in [0, 1]).
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("read_sigma", self.read_sigma);
    v("shot_gain", self.shot_gain);
    v("exposure_sigma", self.exposure_sigma);
    v("exposure_period_s", self.exposure_period_s);
    v("blur_shutter", self.blur_shutter);
  }
};

/// Named colour-noise settings (`strux synth --image-noise`).
///  - none: off (the default; outputs as before).
///  - realistic: a consumer RGB-D colour camera indoors (Kinect v1 / Xtion class): read noise
///    2 levels, shot gain 0.06 (sigma ~4 levels at level 200), exposure +-8 % over ~7 s, shutter
///    40 % of the frame interval (13 ms at 30 Hz).
///  - strong: dim light: read noise 4, shot gain 0.15, exposure +-20 %, shutter 90 %.
enum class ImageNoisePreset { kNone, kRealistic, kStrong };

/// The ColorNoiseConfig of `preset`.
ColorNoiseConfig ColorNoiseFor(ImageNoisePreset preset);

/// Exposure gain (> 0, 1 = nominal) of `config` at time `t_s` seconds for sequence seed `seed`:
/// exp(exposure_sigma * a smooth signal in [-1, 1] whose phases come from the seed). 1 when
/// exposure_sigma is 0.
double ExposureGainAt(const ColorNoiseConfig& config, uint64_t seed, double t_s);

/// Renderer configuration.
struct RenderConfig {
  double fx = 525.0;             ///< Focal length x, pixels.
  double fy = 525.0;             ///< Focal length y, pixels.
  double cx = 319.5;             ///< Principal point x, pixels.
  double cy = 239.5;             ///< Principal point y, pixels.
  int width = 640;               ///< Image width, pixels.
  int height = 480;              ///< Image height, pixels.
  double depth_scale = 5000.0;   ///< Raw depth units per metre.
  bool render_color = true;      ///< False: skip texturing (colour image left empty).
  DepthNoiseConfig noise;        ///< Depth noise model.
  DepthBiasConfig depth_bias;    ///< Systematic depth error (off by default; also with noise off).
  ColorNoiseConfig color_noise;  ///< Photometric noise of the colour image (off by default).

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
    v("color_noise", self.color_noise);
  }
};

/// Per-frame photometric state passed to Renderer::Render (sequence.cpp derives it from the
/// frame time and the previous pose).
struct FramePhotometry {
  double exposure_gain = 1.0;  ///< Multiplies the colour (before the sensor noise).
  bool has_previous = false;   ///< True: T_world_previous is set (motion blur needs it).
  Eigen::Isometry3d T_world_previous = Eigen::Isometry3d::Identity();  ///< Previous frame's
                                                                       ///< camera-to-world pose.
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
  /// `photometry` feeds config().color_noise (exposure, motion blur); it has no effect while
  /// color_noise is off, except that an exposure gain other than 1 is still applied.
  RenderedFrame Render(const Eigen::Isometry3d& T_world_camera, uint64_t frame_seed,
                       const FramePhotometry& photometry = {});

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
  std::vector<float> t_scratch_;  ///< Per-pixel ray parameter of the primary hits (motion blur).
  std::vector<Eigen::Vector3f> rgb_scratch_;  ///< Linear colour before the photometric model.

  /// Applies config_.color_noise to the linear colour in rgb_scratch_ and writes `out->color`.
  void ApplyColorNoise(const Eigen::Isometry3d& T_world_camera, uint64_t frame_seed,
                       const FramePhotometry& photometry, RenderedFrame* out);
};

}  // namespace strux::synth

namespace strux {
template <>
struct EnumNames<synth::ImageNoisePreset> {
  static constexpr std::array<std::pair<synth::ImageNoisePreset, const char*>, 3> kTable{{
      {synth::ImageNoisePreset::kNone, "none"},
      {synth::ImageNoisePreset::kRealistic, "realistic"},
      {synth::ImageNoisePreset::kStrong, "strong"},
  }};
};
template <>
struct EnumNames<synth::DepthBiasPreset> {
  static constexpr std::array<std::pair<synth::DepthBiasPreset, const char*>, 3> kTable{{
      {synth::DepthBiasPreset::kNone, "none"},
      {synth::DepthBiasPreset::kKinect, "kinect"},
      {synth::DepthBiasPreset::kStrong, "strong"},
  }};
};
}  // namespace strux
