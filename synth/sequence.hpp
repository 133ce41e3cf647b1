#pragma once
/// \file sequence.hpp
/// Renders a whole synthetic sequence and writes it in the TUM RGB-D layout with full ground
/// truth (docs/formats.md, "strux synth output"). Target strux::synth_io.
///
/// With pose drift (SynthConfig::pose_drift enabled) the sequence folder DIR stays exactly as
/// without it (DIR/groundtruth.txt holds the exact poses that `strux eval frames --gt DIR` and
/// `strux eval floor --dataset tum:DIR` read, with DIR/scene.json), and DIR/drifted/ is added: a
/// second TUM-layout view of the same frames whose groundtruth.txt holds the drifted poses
/// (rgb.txt, depth.txt and associations.txt name ../rgb/ and ../depth/, plus intrinsics.txt and
/// gravity.txt; no scene.json, no images). Run the pipeline on the drifted poses with
/// `strux detect --dataset tum:DIR/drifted --labels DIR/label_pred ...` (strux detect has no
/// --poses option: it reads the groundtruth.txt of its dataset folder) and evaluate against DIR:
/// frame indices are the same in both views.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "synth/ground_truth.hpp"
#include "synth/pose_drift.hpp"
#include "synth/renderer.hpp"
#include "synth/scene.hpp"
#include "synth/seg_noise.hpp"
#include "synth/trajectory.hpp"

namespace strux::synth {

/// Everything `strux synth` needs besides the scene.
struct SynthConfig {
  uint64_t seed = 1;            ///< Seed of trajectory, noise and segmentation errors.
  RenderConfig render;          ///< Camera and depth noise.
  TrajectoryConfig trajectory;  ///< Camera path (frames, speed, clearance).
  OdometryConfig odometry;      ///< Drift of odometry.txt.
  PoseDriftConfig pose_drift;   ///< Drift of DIR/drifted/groundtruth.txt (off by default).
  SegNoiseLevel seg_noise = SegNoiseLevel::kMedium;  ///< Level of label_pred/ errors.
  bool write_seg = true;                             ///< Write label_pred/ and confidence/.

  /// Validates the nested configs (throws std::invalid_argument).
  void Validate() const {
    render.Validate();
    trajectory.Validate();
    odometry.Validate();
    pose_drift.Validate();
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("seed", self.seed);
    v("render", self.render);
    v("trajectory", self.trajectory);
    v("odometry", self.odometry);
    v("pose_drift", self.pose_drift);
    v("seg_noise", self.seg_noise);
    v("write_seg", self.write_seg);
  }
};

/// What was written.
struct SynthSummary {
  std::string dir;                ///< Output folder.
  size_t frames = 0;              ///< Frames written.
  double median_render_ms = 0.0;  ///< Median ray-casting time per frame (one thread), ms.
  double total_s = 0.0;           ///< Wall time of the whole run, seconds.
  GroundTruthScene scene;         ///< The ground truth written to scene.json.
  Trajectory trajectory;          ///< Ground-truth poses.
  DriftedPoses drifted;  ///< Poses of DIR/drifted/groundtruth.txt (empty without pose drift).
};

/// Called after each frame with (frames done, total).
using SynthProgress = std::function<void(size_t, size_t)>;

/// Builds `desc`, plans the trajectory, renders every frame and writes the sequence to
/// `out_dir` (created if needed; existing files are overwritten). Throws std::invalid_argument
/// for a bad scene/config, std::runtime_error when no trajectory fits, io::InputError when a file
/// cannot be written.
SynthSummary WriteSynthSequence(const SceneDescription& desc, const SynthConfig& config,
                                const std::string& out_dir, const SynthProgress& progress = {});

}  // namespace strux::synth
