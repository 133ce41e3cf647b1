#include "strux/pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

namespace strux::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void SortByPlane(std::vector<components::RejectedPlane>& rejected) {
  std::sort(rejected.begin(), rejected.end(),
            [](const components::RejectedPlane& a, const components::RejectedPlane& b) {
              return a.plane_index < b.plane_index;
            });
}

}  // namespace

Pipeline::Pipeline(const PipelineConfig& config, semantics::ClassMap class_map,
                   std::optional<Eigen::Vector3d> gravity_world, bool gravity_for_unposed)
    : config_(config),
      detector_(config.detector, config.sensor),
      semantic_(config.semantic, std::move(class_map), config.sensor),
      validator_(config.validation, config.sensor),
      floor_tracker_(config.floor_tracker),
      free_top_memory_(config.free_top_memory),
      gravity_tracker_(config.gravity),
      gravity_world_(std::move(gravity_world)),
      gravity_for_unposed_(gravity_for_unposed) {
  config_.Validate();
  if (gravity_world_) {
    if (!(gravity_world_->norm() > 1e-9) || !gravity_world_->allFinite())
      throw std::invalid_argument("Pipeline: gravity direction must be a finite non-zero vector");
    gravity_world_->normalize();
  }
}

GeometricResult Pipeline::DetectGeometry(const RgbdFrame& frame) {
  const auto t0 = Clock::now();
  GeometricResult g;
  g.detection = detector_.Detect(frame.depth, frame.camera);
  g.detect_ms = MsSince(t0);
  return g;
}

SemanticResult Pipeline::ExtractSemantics(const RgbdFrame& frame,
                                          const semantics::LabelMap& labels) {
  const auto t0 = Clock::now();
  SemanticResult s;
  s.semantic = semantic_.Extract(labels, frame.depth, frame.camera, frame.index);
  s.semantic_ms = MsSince(t0);
  return s;
}

std::optional<components::UpEstimate> Pipeline::SequenceUp(
    const RgbdFrame& frame, const std::vector<DetectedPlane>& planes) {
  using components::UpSource;
  // Known gravity: from the world frame through the pose, or as given for unposed frames.
  if (gravity_world_ && frame.T_world_camera) {
    return components::UpEstimate{-(frame.T_world_camera->linear().transpose() * *gravity_world_),
                                  UpSource::kGiven};
  }
  if (gravity_world_ && gravity_for_unposed_)
    return components::UpEstimate{-*gravity_world_, UpSource::kGiven};
  // Otherwise the sequence's estimate: the world up through the pose, or the carried one.
  const components::GravityEstimate g = gravity_tracker_.Update(planes, frame.T_world_camera);
  switch (g.source) {
    case components::GravitySource::kWorld:
      return components::UpEstimate{g.up_cam, UpSource::kWorld};
    case components::GravitySource::kFloor:
      return components::UpEstimate{g.up_cam, UpSource::kFloor};
    case components::GravitySource::kWalls:
      return components::UpEstimate{g.up_cam, UpSource::kWalls};
    case components::GravitySource::kCarried:
      return components::UpEstimate{g.up_cam, UpSource::kCarried};
    case components::GravitySource::kPrior:
      break;
  }
  return std::nullopt;  // no evidence yet: the caller estimates up from this frame alone
}

FrameResult Pipeline::Combine(const RgbdFrame& frame, GeometricResult geometric,
                              SemanticResult semantic) {
  FrameResult r;
  r.frame_index = frame.index;
  r.timestamp = frame.timestamp;
  r.T_world_camera = frame.T_world_camera;
  r.width = geometric.detection.width;
  r.height = geometric.detection.height;
  r.inlier_stride_px = geometric.detection.stride_px;
  r.planes = std::move(geometric.detection.planes);
  r.has_segmentation = semantic.semantic.has_segmentation;
  r.timings.detect_ms = geometric.detect_ms;
  r.timings.segment_ms = semantic.segment_ms;
  r.timings.semantic_ms = semantic.semantic_ms;
  // Stage 3: fusion (validated, labelled planes), or labels from geometry (`none`), and up.
  auto t0 = Clock::now();
  Labelled labelled = LabelPlanes(frame, semantic.semantic, r);
  r.timings.fusion_ms = MsSince(t0);
  t0 = Clock::now();
  r.semantic_planes = std::move(semantic.semantic.planes);
  // Stage 4: dangling removal + structural validation against gravity and the floor height.
  const components::HeightFrame hf = ValidateComponents(frame, std::move(labelled), r);
  // Stage 4b-c: completion, the free-top and furniture tests, their verdicts and the refit.
  const Image<uint8_t> no_labels;
  CompleteComponents(frame, r.has_segmentation ? semantic.semantic.class_image : no_labels, hf, r);
  r.timings.validation_ms = MsSince(t0);
  return r;
}

Pipeline::Labelled Pipeline::LabelPlanes(const RgbdFrame& frame,
                                         const semantics::SemanticPlanesResult& semantic,
                                         const FrameResult& r) {
  // Up: known gravity, else the gravity tracker's (SequenceUp), else this frame's (EstimateUp).
  Labelled out;
  const double prior_tol = config_.validation.gravity_prior_tol_deg;
  const auto known = SequenceUp(frame, r.planes);
  if (r.has_segmentation) {
    auto fused = components::Fuse(r.planes, semantic, r.width, r.height, config_.fusion);
    out.candidates = std::move(fused.validated);
    out.rejected = std::move(fused.rejected);
    out.up = known ? *known : components::EstimateUp(r.planes, out.candidates, prior_tol);
    return out;
  }
  if (known) {
    out.up = *known;
  } else {
    // Gravity from geometry: label against the camera-y prior first, then estimate up.
    const auto rough =
        components::LabelFromGeometry(r.planes, -Eigen::Vector3d::UnitY(), prior_tol);
    out.up = components::EstimateUp(r.planes, rough.candidates, prior_tol);
  }
  if (known || config_.gravity.label_when_up_unknown) {
    auto labels = components::LabelFromGeometry(r.planes, out.up.up_cam,
                                                config_.validation.geometry_label_tol_deg);
    out.candidates = std::move(labels.candidates);
    out.rejected = std::move(labels.rejected);
    return out;
  }
  // No up yet and an ambiguous view (a tilted camera): geometry alone cannot tell a desk from a
  // wall, so nothing is labelled in this frame.
  out.up = components::UpEstimate{};  // reported as `prior`: up is not known
  for (size_t i = 0; i < r.planes.size(); ++i)
    out.rejected.push_back({static_cast<int>(i), r.planes[i].plane_cam,
                            components::SemanticClass::kNone,
                            components::RejectReason::kUpUnknown});
  return out;
}

components::HeightFrame Pipeline::ValidateComponents(const RgbdFrame& frame, Labelled labelled,
                                                     FrameResult& r) {
  r.up_cam = labelled.up.up_cam;
  r.up_source = labelled.up.source;
  components::ValidationContext ctx;
  ctx.up_cam = labelled.up.up_cam;
  ctx.T_world_camera = frame.T_world_camera;
  if (frame.T_world_camera && gravity_world_) ctx.up_world = -*gravity_world_;
  if (labelled.up.source == components::UpSource::kWorld)
    ctx.up_world = gravity_tracker_.up_world();
  ctx.floor_reference_m = floor_tracker_.Reference();
  auto validated = validator_.Validate(r.planes, labelled.candidates, ctx);
  if (frame.T_world_camera) floor_tracker_.Update(validated.floor_observations);
  r.components = std::move(validated.components);
  r.floor_height_m = validated.floor_height_m;
  r.rejected = std::move(labelled.rejected);
  r.rejected.insert(r.rejected.end(), validated.rejected.begin(), validated.rejected.end());
  // With a pose and the sequence's floor: the floor's pieces are one component.
  if (frame.T_world_camera && floor_tracker_.ReferencePlane()) {
    components::AbsorbTrackedFloorPieces(r.planes, *TrackedFloorCam(frame), config_.sensor,
                                         config_.completion, frame.T_world_camera, &r.components,
                                         &r.rejected);
  }
  SortByPlane(r.rejected);
  return components::MakeHeightFrame(ctx);
}

void Pipeline::CompleteComponents(const RgbdFrame& frame, const Image<uint8_t>& class_image,
                                  const components::HeightFrame& hf, FrameResult& r) {
  // Completion with the labelled pixels on the components' planes (only with a segmentation:
  // the `none` ablation has no labels to trust), then the free-top test.
  const SensorConfig& sensor = config_.sensor;
  auto completed =
      components::CompleteComponents(r.planes, r.components, class_image, frame.depth, frame.camera,
                                     r.inlier_stride_px, r.up_cam, sensor, config_.completion);
  // With a pose and the sequence's floor: the frame's floor pixels join its floor.
  if (const auto tracked = TrackedFloorCam(frame)) {
    components::CompleteFloorFromTrack(r.planes, r.components, *tracked, frame.depth, frame.camera,
                                       r.inlier_stride_px, sensor, config_.completion, &completed);
  }
  // Walls whose top edge is in view at furniture height under a counter or desk top (the floor
  // height relative to the camera centre).
  std::optional<double> floor_height_cam;
  if (r.floor_height_m) floor_height_cam = *r.floor_height_m - hf.camera_height_m;
  components::FurnitureTopTest(r.planes, r.components, frame.depth, frame.camera,
                               r.inlier_stride_px, r.up_cam, floor_height_cam, sensor,
                               config_.completion, &completed);
  // Stage 4c: with a pose, walls whose top is out of view inherit the free-top verdicts of
  // earlier views of their world surface.
  const std::vector<uint8_t> seen_free =
      frame.T_world_camera ? RememberFreeTops(frame, r.planes, r.components, completed, hf.up_world)
                           : std::vector<uint8_t>(r.components.size(), 0);
  auto finished = components::ApplyCompletion(
      r.planes, std::move(r.components), std::move(completed), seen_free, frame.depth, frame.camera,
      frame.T_world_camera, sensor, config_.completion);
  r.components = std::move(finished.kept);
  r.rejected.insert(r.rejected.end(), finished.rejected.begin(), finished.rejected.end());
  SortByPlane(r.rejected);
}

std::optional<Plane> Pipeline::TrackedFloorCam(const RgbdFrame& frame) const {
  if (!frame.T_world_camera || !floor_tracker_.ReferencePlane()) return std::nullopt;
  return floor_tracker_.ReferencePlane()->Transformed(frame.T_world_camera->inverse());
}

std::vector<uint8_t> Pipeline::RememberFreeTops(const RgbdFrame& frame,
                                                const std::vector<DetectedPlane>& planes,
                                                const std::vector<components::Component>& comps,
                                                const components::CompletionResult& completed,
                                                const Eigen::Vector3d& up_world) {
  std::vector<uint8_t> seen_free(comps.size(), 0);
  if (!config_.free_top_memory.enabled) return seen_free;  // skip the back-projection too
  std::vector<components::WallView> views;
  std::vector<size_t> view_component;
  std::vector<int32_t> pixels;
  for (size_t i = 0; i < comps.size(); ++i) {
    const auto& c = comps[i];
    if (c.label != components::SemanticClass::kWall) continue;
    pixels = completed.pixels[i];
    for (const int pi : c.plane_indices) {
      const auto& in = planes[static_cast<size_t>(pi)].inlier_pixels;
      pixels.insert(pixels.end(), in.begin(), in.end());
    }
    auto view = components::MakeWallView(c.plane_cam, pixels, frame.depth, frame.camera,
                                         *frame.T_world_camera, up_world, completed.top_edge[i]);
    if (!view) continue;
    views.push_back(*view);
    view_component.push_back(i);
  }
  const auto judged = free_top_memory_.Update(views, up_world.normalized());
  for (size_t k = 0; k < views.size(); ++k) seen_free[view_component[k]] = judged.reject[k];
  return seen_free;
}

FrameResult Pipeline::ProcessFrame(const RgbdFrame& frame, const semantics::LabelMap& labels) {
  // Stage 2 (semantic validator): class filtration + weighted RANSAC per segment.
  SemanticResult semantic = ExtractSemantics(frame, labels);
  // Stage 1 (geometric estimator): planes of the depth image.
  GeometricResult geometric = DetectGeometry(frame);
  // Stages 3-4: fusion, dangling removal, structural validation, floor tracking.
  return Combine(frame, std::move(geometric), std::move(semantic));
}

}  // namespace strux::pipeline
