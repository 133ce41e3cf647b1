/// strux demo: renders a small synthetic apartment sequence, reads it back through the TUM
/// reader, runs the pipeline stages that exist (today: the geometric estimator) and compares the
/// result with the exact ground truth.
#include <malloc.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "io/dataset.hpp"
#include "strux/detection/plane_detector.hpp"
#include "synth/ground_truth.hpp"
#include "synth/ground_truth_io.hpp"
#include "synth/presets.hpp"
#include "synth/sequence.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct DemoOptions {
  std::string out_dir;
  std::string preset = "apartment";
  uint64_t seed = 1;
  int frames = 60;
  double rate_hz = 5.0;
  std::string method = "organized";
  bool keep = false;
  bool per_frame = true;
};

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Visible / matched counts of one component type.
struct Tally {
  int visible = 0;
  int matched = 0;
  void Add(const synth::FrameMatchResult& r, const std::string& type) {
    for (const auto& c : r.components) {
      if (c.gt.type != type) continue;
      ++visible;
      matched += c.detected_index >= 0;
    }
  }
  std::string Percent() const {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%5.1f%%", visible ? 100.0 * matched / visible : 0.0);
    return buf;
  }
};

void RunDemo(const DemoOptions& o) {
  // Frame buffers are allocated and freed at frame rate: keep them on the heap instead of
  // mmap/munmap, whose page faults cost more than the ray casting itself (notably in VMs).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  const auto t0 = Clock::now();
  // 1. Render the sequence.
  std::string dir = o.out_dir;
  const bool temporary = dir.empty();
  if (temporary) {
    std::string tmpl = (fs::temp_directory_path() / "strux-demo-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("strux demo: cannot create a temp folder");
    dir = tmpl;
  }
  synth::SynthConfig cfg;
  cfg.seed = o.seed;
  cfg.trajectory.frames = o.frames;
  cfg.trajectory.rate_hz = o.rate_hz;
  // Remove a temporary folder however the demo ends.
  struct Cleanup {
    std::string dir;
    bool active;
    ~Cleanup() {
      if (!active) return;
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir, temporary && !o.keep};
  std::printf("strux demo: rendering %d frames at %.0f Hz of the '%s' preset (seed %llu) into %s\n",
              o.frames, o.rate_hz, o.preset.c_str(), static_cast<unsigned long long>(o.seed),
              dir.c_str());
  const auto summary = synth::WriteSynthSequence(synth::MakePreset(o.preset, o.seed), cfg, dir);
  std::printf(
      "  %zu surfaces, %zu building components, %zu rooms; render %.2f ms/frame "
      "(median), sequence written in %.2f s\n",
      summary.scene.surfaces.size(), summary.scene.components.size(), summary.scene.rooms.size(),
      summary.median_render_ms, summary.total_s);

  // 2. Read it back as any TUM sequence and detect planes.
  const auto dataset = io::OpenDataset("tum:" + dir);
  const synth::GroundTruthScene gt = synth::LoadGroundTruthScene(dir + "/scene.json");
  detection::PlaneDetectorConfig det_cfg;
  det_cfg.method = FromString<detection::Method>(o.method);
  detection::PlaneDetector detector(det_cfg);
  synth::PlaneMatchConfig match_cfg;  // 10 deg, 10 cm, >= 1000 px, walls and floors
  std::printf("  %s; detector: %s\n\n", dataset->Describe().c_str(), o.method.c_str());
  if (o.per_frame) {
    std::printf("%5s %7s %6s %11s %11s %8s\n", "frame", "planes", "depth", "walls", "floors",
                "det ms");
  }
  Tally walls, floors;
  std::vector<double> det_ms;
  for (size_t i = 0; i < dataset->size(); ++i) {
    const RgbdFrame f = dataset->Read(i);
    const Eigen::Isometry3d T_world_camera =
        f.T_world_camera ? *f.T_world_camera : summary.trajectory.T_world_camera[i];
    const auto instance =
        synth::ReadInstanceImage(synth::GroundTruthImagePath(dir, "instance", f.color_name));
    const auto a = Clock::now();
    const auto det = detector.Detect(f.depth, f.camera);
    det_ms.push_back(Ms(a, Clock::now()));
    const auto match =
        synth::MatchPlanesToGroundTruth(gt, instance, T_world_camera, det.planes, match_cfg);
    Tally fw, ff;
    fw.Add(match, "wall");
    ff.Add(match, "floor");
    walls.visible += fw.visible;
    walls.matched += fw.matched;
    floors.visible += ff.visible;
    floors.matched += ff.matched;
    if (o.per_frame) {
      size_t valid = 0;
      for (uint16_t r : f.depth.raw.data) valid += DepthImage::IsValid(r);
      std::printf("%5zu %7zu %5.0f%% %5d / %-3d %5d / %-3d %8.2f\n", i, det.planes.size(),
                  100.0 * valid / std::max<size_t>(1, f.depth.raw.pixels()), fw.matched, fw.visible,
                  ff.matched, ff.visible, det_ms.back());
    }
  }
  std::printf(
      "\nvisible ground-truth components detected (normal within %.0f deg, offset within "
      "%.0f cm, >= %d px):\n",
      match_cfg.angle_tol_deg, 100 * match_cfg.offset_tol_m, match_cfg.min_pixels);
  std::printf("  walls   %4d / %-4d %s\n", walls.matched, walls.visible, walls.Percent().c_str());
  std::printf("  floors  %4d / %-4d %s\n", floors.matched, floors.visible,
              floors.Percent().c_str());
  Tally all{walls.visible + floors.visible, walls.matched + floors.matched};
  std::printf("  total   %4d / %-4d %s\n", all.matched, all.visible, all.Percent().c_str());
  std::printf("plane detection: median %.2f ms/frame; demo total %.2f s\n", Median(det_ms),
              Ms(t0, Clock::now()) / 1000.0);
  if (!cleanup.active) std::printf("sequence kept in %s\n", dir.c_str());
}

}  // namespace

void RegisterDemo(CLI::App& app) {
  auto opts = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Render a synthetic apartment, run strux on it and score it against ground truth");
  cmd->add_option("--out", opts->out_dir, "Keep the rendered sequence in this folder");
  cmd->add_option("--preset", opts->preset, "Scene preset")->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Seed")->capture_default_str();
  cmd->add_option("--frames", opts->frames, "Number of frames")->capture_default_str();
  cmd->add_option("--rate-hz", opts->rate_hz,
                  "Frame rate of the rendered walk (5 Hz: 60 frames cover 12 s of walking)")
      ->capture_default_str();
  cmd->add_option("--method", opts->method, "Plane detector: organized or ransac")
      ->capture_default_str();
  cmd->add_flag("--keep", opts->keep, "Keep the temporary sequence folder");
  cmd->add_flag("!--no-per-frame", opts->per_frame, "Print only the totals");
  cmd->callback([opts] { RunDemo(*opts); });
}

}  // namespace strux::apps
