#pragma once
/// \file floor_eval.hpp
/// `strux eval floor`: per frame, is the reference floor among the planes a run wrote
/// (DIR/planes.jsonl) and among its floor components (DIR/components.jsonl, when present),
/// within 2 deg and 3 cm in the camera frame?
///
/// The reference floor: for a `strux synth` sequence (scene.json beside the frames) the
/// ground-truth floor plane(s), moved into each camera frame with the ground-truth pose; for any
/// other posed dataset the io readers open (7-Scenes, TUM with groundtruth.txt, ICL-NUIM,
/// ScanNet) one world-frame floor fitted once to the depth of the posed frames
/// (FitReferenceFloorWorld, eval/floor_reference.hpp, as the redkitchen benchmark).
/// A frame "sees" the floor when at least min_visible_fraction of its pixels (0.98 %: the
/// redkitchen benchmark's 3000 pixels at 640x480) have valid depth within visible_band_m (3 cm)
/// of the reference floor; only those frames are scored.

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "eval/floor_reference.hpp"
#include "strux/geometry/config.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::eval {

/// Where the reference floor comes from.
enum class FloorReference {
  kAuto,         ///< Ground truth when the dataset folder has scene.json, else kFit.
  kGroundTruth,  ///< The strux synth ground truth (scene.json + groundtruth.txt).
  kFit,          ///< Fitted to the posed frames' depth (FitReferenceFloorWorld).
};

/// Tolerances and options of the floor evaluation.
struct FloorEvalConfig {
  double angle_tol_deg = 2.0;                       ///< Max normal angle of a match, degrees.
  double offset_tol_m = 0.03;                       ///< Max |d - d_ref| of a match, metres.
  double visible_band_m = 0.03;                     ///< Floor pixels lie within this of it, metres.
  double min_visible_fraction = kMinFloorFraction;  ///< Min floor pixels / image pixels.
  int block_frames = 100;    ///< Rows per block of this many frame indices (0 = no blocks).
  int max_fit_frames = 200;  ///< Fit on at most this many posed frames (evenly spaced).
  int fit_block_frames = 0;  ///< kFit: one reference per block of this many frame indices
                             ///< (0 = one for the whole sequence).
  FloorReference reference = FloorReference::kAuto;  ///< Ground truth or fitted.
  double frame_refit_band_m = 0.0;  ///< > 0: score against the reference refitted to each
                                    ///< frame's depth within this band (RefitFloorToFrame).

  /// Throws std::invalid_argument naming the field for a non-positive tolerance, a fraction
  /// outside [0, 1], a negative block size or max_fit_frames < 1.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("angle_tol_deg", self.angle_tol_deg);
    v("offset_tol_m", self.offset_tol_m);
    v("visible_band_m", self.visible_band_m);
    v("min_visible_fraction", self.min_visible_fraction);
    v("block_frames", self.block_frames);
    v("max_fit_frames", self.max_fit_frames);
    v("fit_block_frames", self.fit_block_frames);
    v("reference", self.reference);
    v("frame_refit_band_m", self.frame_refit_band_m);
  }
};

/// Result of one frame.
struct FloorFrameResult {
  size_t frame = 0;             ///< Frame index in the sequence.
  bool has_pose = false;        ///< The frame has a pose (else it is not scored).
  size_t floor_pixels = 0;      ///< Valid pixels within visible_band_m of the reference floor.
  double floor_fraction = 0.0;  ///< floor_pixels / image pixels.
  bool visible = false;         ///< floor_fraction >= min_visible_fraction (and has_pose).
  Plane floor_cam;              ///< The reference floor in the camera frame (canonical).
  bool frame_refit = false;     ///< floor_cam was refitted to this frame (frame_refit_band_m).
  PlaneMatch planes;            ///< Best of the frame's planes (planes.jsonl).
  bool has_components = false;  ///< components.jsonl exists and holds this frame.
  PlaneMatch components;        ///< Best of the frame's floor components (index into them).
};

/// Per-frame scoring (no I/O): the reference floors `floors_cam` (camera frame; the one with the
/// most pixels near it is the frame's reference), the frame's depth, its planes and, when known,
/// its floor components.
FloorFrameResult EvaluateFloorFrame(const DepthImage& depth, const PinholeCamera& camera,
                                    const std::vector<Plane>& floors_cam,
                                    const std::vector<Plane>& planes_cam,
                                    const std::optional<std::vector<Plane>>& floor_components_cam,
                                    const FloorEvalConfig& config);

/// Counts and medians over a set of frames.
struct FloorSummary {
  size_t first_frame = 0, last_frame = 0;  ///< Frame index range covered (inclusive).
  size_t frames = 0;                       ///< Frames in the prediction.
  size_t visible = 0;                      ///< Of those, posed frames that see the floor.
  size_t in_planes = 0;                    ///< Visible frames with the floor among the planes.
  size_t with_components = 0;              ///< Visible frames present in components.jsonl.
  size_t in_components = 0;                ///< Visible frames with a matching floor component.
  double median_angle_deg = 0.0;           ///< Median angle of the matched plane (found frames).
  double median_abs_offset_m = 0.0;        ///< Median |offset| of the matched plane (found frames).
  double median_offset_m = 0.0;            ///< Median signed offset (found frames; > 0 = farther).
  double median_comp_angle_deg = 0.0;      ///< The same for the matched floor components.
  double median_comp_abs_offset_m = 0.0;   ///< Median |offset| of the matched floor components.
};

/// Summary of `frames` (NaN medians when nothing was found).
FloorSummary SummarizeFloor(const std::vector<FloorFrameResult>& frames);

/// A reference floor fitted to the posed frames of one range of frame indices.
struct FittedFloor {
  size_t first_frame = 0;  ///< First frame index of the range.
  size_t last_frame = 0;   ///< Last frame index of the range (inclusive).
  size_t frames = 0;       ///< Posed frames the fit used.
  size_t step = 1;         ///< Every step-th frame of the range was read.
  Plane floor_world;       ///< The fitted floor, world frame, normal up.
  bool fallback = false;   ///< The range's own fit failed: this is the whole sequence's fit.
};

/// One evaluated sequence.
struct FloorSequenceResult {
  std::string dataset;                   ///< The dataset spec.
  std::string pred_dir;                  ///< The prediction folder.
  std::string reference;                 ///< "ground truth (...)" or "fitted (...)".
  std::vector<FittedFloor> fits;         ///< The fitted world floors (kFit only), by frame range.
  bool has_components = false;           ///< components.jsonl was found.
  std::vector<FloorFrameResult> frames;  ///< Per predicted frame, in planes.jsonl order.
};

/// Evaluates `pred_dir` (planes.jsonl, optional components.jsonl) against the reference floor
/// of the dataset `dataset_spec` (io::OpenDataset). Throws io::InputError naming the file (and
/// line) for missing or malformed input, BadDatasetError for an unusable dataset, and
/// std::runtime_error when a fit is needed and impossible (no posed frames, no floor).
FloorSequenceResult EvaluateFloorSequence(const std::string& dataset_spec,
                                          const std::string& pred_dir,
                                          const FloorEvalConfig& config);

/// Markdown table per sequence: one row per block of config.block_frames frame indices and one
/// for all frames (frames, seeing the floor, found in planes, found as floor component, median
/// angle / |offset| / signed offset).
std::string FormatFloorTable(const std::vector<FloorSequenceResult>& results,
                             const FloorEvalConfig& config);

/// JSON: {"criteria": {...}, "sequences": [{..., "all": {...}, "blocks": [...],
/// "frames": [...]}]}.
std::string FormatFloorJson(const std::vector<FloorSequenceResult>& results,
                            const FloorEvalConfig& config);

}  // namespace strux::eval

namespace strux {
template <>
struct EnumNames<eval::FloorReference> {
  static constexpr std::array<std::pair<eval::FloorReference, const char*>, 3> kTable{{
      {eval::FloorReference::kAuto, "auto"},
      {eval::FloorReference::kGroundTruth, "gt"},
      {eval::FloorReference::kFit, "fit"},
  }};
};
}  // namespace strux
