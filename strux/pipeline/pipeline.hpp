#pragma once
/// \file pipeline.hpp
/// The per-frame pipeline of the paper: geometric estimator (stage 1) and semantic validator
/// (stage 2) on one frame, then geometric-semantic fusion (3) and post-processing (4).
/// ProcessFrame runs it all on the calling thread; the runtime (runtime.hpp) calls the halves
/// DetectGeometry / ExtractSemantics on two threads and Combine in order.

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <vector>

#include "strux/components/completion.hpp"
#include "strux/components/component.hpp"
#include "strux/components/free_top_memory.hpp"
#include "strux/components/fusion.hpp"
#include "strux/components/geometry_labels.hpp"
#include "strux/components/gravity.hpp"
#include "strux/components/structural_validation.hpp"
#include "strux/detection/plane_detector.hpp"
#include "strux/geometry/frame.hpp"
#include "strux/geometry/sensor.hpp"
#include "strux/pipeline/keyframes.hpp"
#include "strux/pipeline/map_config.hpp"
#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"
#include "strux/semantics/semantic_planes.hpp"

namespace strux::pipeline {

/// All stage configurations of the pipeline (YAML keys = field names, nested).
struct PipelineConfig {
  SensorConfig sensor;                              ///< Depth noise and range (all stages).
  detection::PlaneDetectorConfig detector;          ///< Stage 1: geometric estimator.
  semantics::SemanticPlanesConfig semantic;         ///< Stage 2: semantic planes.
  components::FusionConfig fusion;                  ///< Stage 3: geometric-semantic fusion.
  components::ValidationConfig validation;          ///< Stage 4: dangling removal + validation.
  components::FloorTrackerConfig floor_tracker;     ///< Stage 4: the sequence's floor height.
  components::CompletionConfig completion;          ///< Stage 4b: completion + free-top test.
  components::FreeTopMemoryConfig free_top_memory;  ///< Stage 4c: free-top verdicts over time.
  components::GravityConfig gravity;                ///< Up over the sequence when not given.
  KeyframeConfig keyframes;                         ///< Which frames the runtime processes.
  MapConfig map;  ///< The building map over the sequence (strux map; building_map.hpp).

  /// Validates every section; throws std::invalid_argument naming the bad field.
  void Validate() const {
    sensor.Validate();
    detector.Validate();
    semantic.Validate();
    fusion.Validate();
    validation.Validate();
    floor_tracker.Validate();
    completion.Validate();
    free_top_memory.Validate();
    gravity.Validate();
    keyframes.Validate();
    map.Validate();
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("sensor", self.sensor);
    v("detector", self.detector);
    v("semantic", self.semantic);
    v("fusion", self.fusion);
    v("validation", self.validation);
    v("floor_tracker", self.floor_tracker);
    v("completion", self.completion);
    v("free_top_memory", self.free_top_memory);
    v("gravity", self.gravity);
    v("keyframes", self.keyframes);
    v("map", self.map);
  }
};

/// Wall-clock milliseconds spent in each stage of one frame.
struct StageTimings {
  double detect_ms = 0.0;      ///< Stage 1: plane detection.
  double segment_ms = 0.0;     ///< Segmenter backend (network forward, or reading labels).
  double semantic_ms = 0.0;    ///< Stage 2: class filtration + semantic RANSAC.
  double fusion_ms = 0.0;      ///< Stage 3.
  double validation_ms = 0.0;  ///< Stage 4 (incl. gravity estimation).
  /// Everything except the segmenter backend: detect + semantic + fusion + validation.
  double PipelineMs() const { return detect_ms + semantic_ms + fusion_ms + validation_ms; }
};

/// Output of stage 1 for one frame.
struct GeometricResult {
  detection::PlaneDetectionResult detection;  ///< Planes with inliers.
  double detect_ms = 0.0;                     ///< Time spent.
};

/// Output of stage 2 for one frame.
struct SemanticResult {
  semantics::SemanticPlanesResult semantic;  ///< Labelled planes and the class image.
  double segment_ms = 0.0;                   ///< Segmenter time (set by the caller).
  double semantic_ms = 0.0;                  ///< Semantic plane extraction time.
};

/// Everything the pipeline found in one frame.
struct FrameResult {
  size_t frame_index = 0;                           ///< RgbdFrame::index.
  double timestamp = 0.0;                           ///< RgbdFrame::timestamp, seconds.
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< Pose, when known.
  int width = 0;                                    ///< Depth width (inlier indices refer to it).
  int height = 0;                                   ///< Depth height.
  int inlier_stride_px = 1;                         ///< Inliers are sampled every this many
                                                    ///< pixels in u and v (detector stride).
  std::vector<DetectedPlane> planes;                ///< Stage 1: geometric planes Pi.
  std::vector<semantics::SemanticPlane> semantic_planes;  ///< Stage 2: Pi_Psi.
  bool has_segmentation = false;                          ///< False for the `none` backend.
  std::vector<components::Component> components;          ///< Walls and floors (Pi_kappa).
  std::vector<components::RejectedPlane> rejected;        ///< Every other plane with its reason.
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();     ///< Up used, camera frame.
  components::UpSource up_source = components::UpSource::kPrior;  ///< Where up came from.
  std::optional<double> floor_height_m;  ///< Floor reference used (see validation).
  StageTimings timings;                  ///< Per-stage wall-clock times.
};

/// The per-frame pipeline. Holds the stage objects and the sequence state (the floor tracker, the
/// free-top memory).
/// DetectGeometry and ExtractSemantics touch disjoint state and may run concurrently on two
/// threads; Combine must be called in frame order.
class Pipeline {
 public:
  /// Validates `config` and `class_map` (std::invalid_argument). `gravity_world` is the unit
  /// gravity direction in the world frame of the poses; std::nullopt estimates gravity over the
  /// sequence from the planes (components::GravityTracker; per frame, EstimateUp, where the
  /// tracker has no evidence yet). For frames without a pose it is taken as given in the camera
  /// frame when `gravity_for_unposed` (a user's --gravity for an unposed camera), and estimated
  /// otherwise (a dataset's world gravity says nothing about a frame outside its ground truth).
  Pipeline(const PipelineConfig& config, semantics::ClassMap class_map,
           std::optional<Eigen::Vector3d> gravity_world = std::nullopt,
           bool gravity_for_unposed = true);

  /// Stage 1 (geometric estimator) on `frame.depth`. Not thread-safe with itself.
  GeometricResult DetectGeometry(const RgbdFrame& frame);
  /// Stage 2b (semantic planes) on a label map of the frame (empty map: `none`). Not
  /// thread-safe with itself (scratch buffers), but independent of DetectGeometry.
  SemanticResult ExtractSemantics(const RgbdFrame& frame, const semantics::LabelMap& labels);
  /// Stages 3-4 on the two halves; updates the sequence state. Call in frame order.
  FrameResult Combine(const RgbdFrame& frame, GeometricResult geometric, SemanticResult semantic);
  /// The whole pipeline on one frame, on this thread: ExtractSemantics, DetectGeometry, Combine.
  FrameResult ProcessFrame(const RgbdFrame& frame, const semantics::LabelMap& labels);
  /// Forgets the sequence state (floor tracker, free-top memory, gravity tracker).
  void Reset() {
    floor_tracker_.Reset();
    free_top_memory_.Reset();
    gravity_tracker_.Reset();
  }

  const PipelineConfig& config() const { return config_; }
  const semantics::ClassMap& class_map() const { return semantic_.class_map(); }

 private:
  /// Stage 3's output: labelled candidates, planes rejected on the way, and up.
  struct Labelled {
    std::vector<components::Candidate> candidates;
    std::vector<components::RejectedPlane> rejected;
    components::UpEstimate up;
  };
  /// Stage 3: fusion with the semantic planes, or labels from geometry (`none`), and up.
  Labelled LabelPlanes(const RgbdFrame& frame, const semantics::SemanticPlanesResult& semantic,
                       const FrameResult& r);
  /// Stage 4 into `r` (components, rejections, up, floor height; the floor tracker updated);
  /// returns the heights frame it validated in.
  components::HeightFrame ValidateComponents(const RgbdFrame& frame, Labelled labelled,
                                             FrameResult& r);
  /// Stages 4b-c on `r`: completion, the free-top and furniture tests, the free-top memory,
  /// their verdicts and the completion refit.
  void CompleteComponents(const RgbdFrame& frame, const Image<uint8_t>& class_image,
                          const components::HeightFrame& hf, FrameResult& r);
  /// The floor tracker's plane in the camera frame of a posed frame, when it has one.
  std::optional<Plane> TrackedFloorCam(const RgbdFrame& frame) const;
  /// Stage 4c on a posed frame: per component, 1 = a wall rejected by the free-top memory.
  std::vector<uint8_t> RememberFreeTops(const RgbdFrame& frame,
                                        const std::vector<DetectedPlane>& planes,
                                        const std::vector<components::Component>& comps,
                                        const components::CompletionResult& completed,
                                        const Eigen::Vector3d& up_world);

  /// Up of a frame from known gravity (kGiven) or from the gravity tracker (kWorld, kFloor,
  /// kWalls, kCarried); std::nullopt when neither has it (the caller estimates it per frame).
  /// Updates the tracker when gravity is not known. Call once per frame, in frame order.
  std::optional<components::UpEstimate> SequenceUp(const RgbdFrame& frame,
                                                   const std::vector<DetectedPlane>& planes);

  PipelineConfig config_;
  detection::PlaneDetector detector_;
  semantics::SemanticPlaneExtractor semantic_;
  components::StructuralValidator validator_;
  components::FloorTracker floor_tracker_;
  components::FreeTopMemory free_top_memory_;
  components::GravityTracker gravity_tracker_;
  std::optional<Eigen::Vector3d> gravity_world_;
  bool gravity_for_unposed_ = true;
};

}  // namespace strux::pipeline
