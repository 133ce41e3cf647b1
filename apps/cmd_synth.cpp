/// strux synth: renders a synthetic RGB-D sequence of a preset or user scene in the TUM layout
/// with full ground truth (docs/formats.md).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "apps/commands.hpp"
#include "apps/output_staging.hpp"
#include "apps/run_interrupt.hpp"
#include "synth/presets.hpp"
#include "synth/scene_io.hpp"
#include "synth/sequence.hpp"

namespace strux::apps {
namespace {

struct SynthOptions {
  std::string preset = "room";
  std::string scene_file;
  std::string out_dir;
  std::string seg_noise = "medium";
  bool no_seg = false;
  bool dump_scene = false;
  bool list_presets = false;
  bool no_noise = false;
  bool quiet = false;
  std::string depth_bias = "none";
  std::string image_noise = "none";
  synth::ColorNoiseConfig color_override;  // fields set only when given (see ApplyColorNoise)
  double hfov_deg = 0.0;                   // 0: not given
  synth::DepthBiasConfig bias_override;    // fields set only when given (see ApplyCamera)
  synth::SynthConfig config;
};

/// Camera and depth bias from the options: --hfov-deg (square pixels, centred principal point),
/// the principal point at the image centre when --width/--height change and --cx/--cy are not
/// given, and the --depth-bias preset with the explicit --bias-* fields over it.
void ApplyCameraAndBias(const SynthOptions& o, const CLI::App& cmd, synth::RenderConfig& r) {
  const bool size_given = cmd.count("--width") > 0 || cmd.count("--height") > 0;
  const double cx = r.cx, cy = r.cy;  // as given (or the defaults)
  if (o.hfov_deg != 0.0) r.SetHorizontalFov(r.width, r.height, o.hfov_deg);
  if (size_given || o.hfov_deg != 0.0) {
    r.cx = cmd.count("--cx") ? cx : 0.5 * (r.width - 1);
    r.cy = cmd.count("--cy") ? cy : 0.5 * (r.height - 1);
  }
  r.depth_bias = synth::DepthBiasFor(FromString<synth::DepthBiasPreset>(o.depth_bias));
  synth::DepthBiasConfig& b = r.depth_bias;
  if (cmd.count("--bias-range-quad-per-m")) b.range_quad_per_m = o.bias_override.range_quad_per_m;
  if (cmd.count("--bias-range-z0-m")) b.range_z0_m = o.bias_override.range_z0_m;
  if (cmd.count("--bias-scale-error")) b.scale_error = o.bias_override.scale_error;
  if (cmd.count("--bias-radial-per-tan2")) b.radial_per_tan2 = o.bias_override.radial_per_tan2;
  try {
    b.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("strux synth: --depth-bias / --bias-*: ") + e.what());
  }
}

/// Colour noise from the options: the --image-noise preset with --motion-blur and
/// --exposure-sigma over it.
void ApplyColorNoise(const SynthOptions& o, const CLI::App& cmd, synth::RenderConfig& r) {
  r.color_noise = synth::ColorNoiseFor(FromString<synth::ImageNoisePreset>(o.image_noise));
  if (cmd.count("--motion-blur")) r.color_noise.blur_shutter = o.color_override.blur_shutter;
  if (cmd.count("--exposure-sigma")) {
    r.color_noise.exposure_sigma = o.color_override.exposure_sigma;
  }
}

void RunSynth(const SynthOptions& o, const CLI::App& cmd) {
  // Frame buffers are allocated and freed at frame rate: keep them on the heap instead of
  // mmap/munmap, whose page faults cost more than the ray casting itself (notably in VMs).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  if (o.list_presets) {
    for (const auto& n : synth::PresetNames()) std::printf("%s\n", n.c_str());
    return;
  }
  const synth::SceneDescription desc = o.scene_file.empty()
                                           ? synth::MakePreset(o.preset, o.config.seed)
                                           : synth::LoadSceneDescription(o.scene_file);
  if (o.dump_scene) {
    std::fputs(synth::DumpSceneDescription(desc).c_str(), stdout);
    return;
  }
  if (o.out_dir.empty()) throw std::invalid_argument("strux synth: --out DIR is required");
  synth::SynthConfig cfg = o.config;
  cfg.seg_noise = FromString<synth::SegNoiseLevel>(o.seg_noise);
  cfg.write_seg = !o.no_seg;
  if (o.no_noise) cfg.render.noise.enabled = false;
  ApplyCameraAndBias(o, cmd, cfg.render);
  ApplyColorNoise(o, cmd, cfg.render);
  const auto progress = [&](size_t done, size_t total) {
    ThrowIfInterrupted();  // SIGINT / SIGTERM: stop between frames
    if (!o.quiet && (done % 30 == 0 || done == total)) {
      std::fprintf(stderr, "\rstrux synth: %zu/%zu frames", done, total);
      if (done == total) std::fputc('\n', stderr);
    }
  };
  // All or nothing, as the other commands' outputs (docs/cli.md, "Outputs"): rendered into a
  // staging folder in --out and published when complete (--no-seg removes earlier seg images).
  OutputStaging staging(o.out_dir, {"label_pred", "confidence", "drifted"});
  auto s = synth::WriteSynthSequence(desc, cfg, staging.dir(), progress);
  staging.Commit();
  s.dir = staging.Final(s.dir);
  std::printf(
      "wrote %zu frames of '%s' (seed %llu) to %s: %zu surfaces, %zu components, "
      "%zu rooms; median render %.2f ms/frame, total %.2f s\n",
      s.frames, desc.name.c_str(), static_cast<unsigned long long>(cfg.seed), s.dir.c_str(),
      s.scene.surfaces.size(), s.scene.components.size(), s.scene.rooms.size(), s.median_render_ms,
      s.total_s);
  if (cfg.trajectory.laps > 0) {
    const double walk_m = synth::RouteLengthM(s.trajectory);
    const double mps = walk_m * cfg.trajectory.rate_hz / std::max<double>(1.0, s.frames - 1.0);
    std::printf("walk: %d lap(s), %.1f m in %zu frames (mean %.2f m/s), ends at its start\n",
                cfg.trajectory.laps, walk_m, s.frames, mps);
    if (mps > 1.5) {
      std::printf("note: faster than walking; --frames %.0f gives %.2f m/s\n",
                  std::ceil(walk_m / cfg.trajectory.speed_mps * cfg.trajectory.rate_hz),
                  cfg.trajectory.speed_mps);
    }
  }
  if (!s.drifted.T_world_camera.empty()) {
    const size_t last = s.drifted.T_world_camera.size() - 1;
    std::printf(
        "drifted poses in %s/drifted/groundtruth.txt (after %.2f m: %.3f m, yaw %.2f deg, tilt "
        "%.2f deg); run strux detect --dataset tum:%s/drifted, evaluate against %s\n",
        s.dir.c_str(), s.drifted.walked_m[last], s.drifted.trans_error_m[last].norm(),
        s.drifted.yaw_error_rad[last] * 180.0 / M_PI, s.drifted.tilt_error_rad[last] * 180.0 / M_PI,
        s.dir.c_str(), s.dir.c_str());
  }
}

/// --max-roll-deg / --max-pitch-deg (TrajectoryConfig) and the --drift-* pose drift options
/// (PoseDriftConfig; DIR/drifted/, synth/sequence.hpp).
void AddTiltAndDriftOptions(CLI::App& cmd, synth::SynthConfig& config) {
  cmd.add_option("--max-roll-deg", config.trajectory.max_roll_deg,
                 "Hand-held tilt: the roll sweeps smoothly over [-A, A] degrees (0 = off)")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  cmd.add_option("--max-pitch-deg", config.trajectory.max_pitch_deg,
                 "Hand-held tilt: the pitch sweeps smoothly over [-A, A] degrees (0 = off)")
      ->check(CLI::Range(0.0, 80.0))
      ->capture_default_str();
  cmd.add_option("--drift-cm-per-m", config.pose_drift.trans_cm_per_m,
                 "Pose drift: translation error grows by up to X cm per metre walked; writes "
                 "DIR/drifted/ (poses for strux detect --dataset tum:DIR/drifted), DIR keeps "
                 "the exact ground truth")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--drift-yaw-deg-per-m", config.pose_drift.yaw_deg_per_m,
                 "Pose drift: yaw error grows by up to X degrees per metre walked (DIR/drifted/)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--drift-tilt-deg-per-m", config.pose_drift.tilt_deg_per_m,
                 "Pose drift: tilt error (about a horizontal axis) grows by up to X degrees per "
                 "metre walked (DIR/drifted/)")
      ->check(CLI::NonNegativeNumber);
}

/// --image-noise (and its --motion-blur / --exposure-sigma overrides) and --laps.
void AddImageNoiseAndLapOptions(CLI::App& cmd, SynthOptions& o) {
  cmd.add_option("--image-noise", o.image_noise,
                 "Colour camera noise: none (default: outputs as before), realistic (sensor "
                 "noise, auto-exposure drift, motion blur), strong")
      ->check(CLI::IsMember({"none", "realistic", "strong"}))
      ->capture_default_str();
  cmd.add_option("--motion-blur", o.color_override.blur_shutter,
                 "Motion blur: shutter time as a fraction of the frame interval, 0..1 "
                 "(overrides --image-noise)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--exposure-sigma", o.color_override.exposure_sigma,
                 "Auto-exposure drift: amplitude of the log gain, e.g. 0.1 = +-10 % "
                 "(overrides --image-noise)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--laps", o.config.trajectory.laps,
                 "Walk exactly N rounds of the route and end at the start; the speed is fitted "
                 "to --frames (0 = repeat the route until the frames run out)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
}

}  // namespace

void RegisterSynth(CLI::App& app) {
  auto opts = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Render a synthetic RGB-D building sequence (TUM layout + ground truth)");
  std::string names;
  for (const auto& n : synth::PresetNames()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("--preset", opts->preset, "Scene preset: " + names)->capture_default_str();
  cmd->add_option("--scene", opts->scene_file, "User scene description (YAML or JSON)")
      ->excludes(cmd->get_option("--preset"));
  cmd->add_option("--seed", opts->config.seed, "Seed (scene variation, path, noise)")
      ->capture_default_str();
  cmd->add_option("--frames", opts->config.trajectory.frames, "Number of frames (30 Hz)")
      ->capture_default_str();
  cmd->add_option("--out", opts->out_dir, "Output folder (created)");
  cmd->add_option("--seg-noise", opts->seg_noise,
                  "Segmentation error level of label_pred/: none, low, medium, high")
      ->capture_default_str();
  cmd->add_flag("--no-seg", opts->no_seg, "Do not write label_pred/ and confidence/");
  cmd->add_flag("--no-noise", opts->no_noise, "Exact depth (no Kinect noise model)");
  cmd->add_flag("--dump-scene", opts->dump_scene, "Print the scene description (YAML) and exit");
  cmd->add_flag("--list-presets", opts->list_presets, "Print the preset names and exit");
  auto* fx = cmd->add_option("--fx", opts->config.render.fx, "Focal length x, pixels")
                 ->capture_default_str();
  auto* fy = cmd->add_option("--fy", opts->config.render.fy, "Focal length y, pixels")
                 ->capture_default_str();
  cmd->add_option("--cx", opts->config.render.cx, "Principal point x, pixels")
      ->capture_default_str();
  cmd->add_option("--cy", opts->config.render.cy, "Principal point y, pixels")
      ->capture_default_str();
  // Bounded so that a typo cannot allocate gigabytes of frame buffers (depth, colour, labels).
  cmd->add_option("--width", opts->config.render.width, "Image width, pixels")
      ->capture_default_str()
      ->check(CLI::Range(1, 8192));
  cmd->add_option("--height", opts->config.render.height, "Image height, pixels")
      ->capture_default_str()
      ->check(CLI::Range(1, 8192));
  cmd->add_option("--hfov-deg", opts->hfov_deg,
                  "Horizontal field of view, degrees: fx = fy = (W/2)/tan(hfov/2), principal "
                  "point at the centre (square pixels; the vertical FOV follows from W x H)")
      ->excludes(fx)
      ->excludes(fy)
      ->check(CLI::Range(1.0, 179.0));
  cmd->add_option("--speed", opts->config.trajectory.speed_mps, "Walking speed, m/s")
      ->capture_default_str();
  AddTiltAndDriftOptions(*cmd, opts->config);
  AddImageNoiseAndLapOptions(*cmd, *opts);
  cmd->add_option("--depth-bias", opts->depth_bias,
                  "Systematic depth error: none, kinect (a few cm at 4-5 m and toward the "
                  "corners), strong; the --bias-* options override its fields")
      ->check(CLI::IsMember({"none", "kinect", "strong"}))
      ->capture_default_str();
  cmd->add_option("--bias-range-quad-per-m", opts->bias_override.range_quad_per_m,
                  "Range bias a of a (z - z0)^2, 1/m (signed)");
  cmd->add_option("--bias-range-z0-m", opts->bias_override.range_z0_m,
                  "Depth z0 of zero range bias, m");
  cmd->add_option("--bias-scale-error", opts->bias_override.scale_error,
                  "Linear depth scale error s of s z (signed, e.g. 0.005)");
  cmd->add_option("--bias-radial-per-tan2", opts->bias_override.radial_per_tan2,
                  "Radial bias k of k (x^2 + y^2) z, x, y normalised image coordinates (signed)");
  cmd->add_flag("--quiet", opts->quiet, "No progress output");
  cmd->callback([opts, cmd] { RunSynth(*opts, *cmd); });
}

}  // namespace strux::apps
