#pragma once
/// \file completion.hpp
/// Post-processing step 4b: completion of validated components with the labelled pixels that lie
/// on their planes. The geometric estimator only claims pixels whose local planarity it can
/// verify; far walls (sigma(z) of several cm at 5 m) then keep a few percent of their pixels
/// although their plane is right. A pixel that no geometric plane claimed, that the segmentation
/// labels with the component's class and whose back-projected point lies within
/// sigma_factor * sigma(z) of the component's plane joins that component (the closest one in
/// units of sigma(z) when several qualify). RefitCompletedComponent then refits the plane over
/// the whole visible extent (refit_planes): a far wall's plane from a few verified cells is
/// biased by centimetres to decimetres.
///
/// Then the free-top test: a wall bounds the room up to the ceiling, so above its top edge the
/// image shows the ceiling (a concave junction: nearer than the wall plane continued upward) or
/// the image border. Each column is walked up from the component's topmost pixel, over pixels
/// still on the continued plane, to the first pixel clearly off it. A vertical surface with
/// something *behind* it there (beyond the continued plane by more than top_margin_m) in most
/// decided columns stands in front of the room boundary: a cabinet front or a partition the
/// segmentation called wall (TopEdge::kFree). Mostly nearer surfaces: kClosed. Too few decided
/// columns (the top is out of view): kUnknown, left to the sequence memory (free_top_memory.hpp).

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/sensor.hpp"

namespace strux::components {

/// Configuration of CompleteComponents() and RefitCompletedComponent(). Image sizes are angles
/// of view (PinholeCamera::PixelsForAngle), so one scene at any resolution with the same field of
/// view gets the same verdicts; the depth noise model and range come from the shared
/// SensorConfig.
struct CompletionConfig {
  bool enabled = true;                ///< Run the completion (needs a segmentation).
  double sigma_factor = 3.0;          ///< Band half-width in units of the depth noise sigma(z).
  double min_band_m = 0.01;           ///< Band half-width floor, metres.
  double max_band_m = 0.15;           ///< Band half-width ceiling, metres.
  bool refit_planes = true;           ///< Refit the plane over inliers + added pixels.
  double max_refit_angle_deg = 10.0;  ///< Keep the old plane if the refit turns more.
  /// Robust passes of the refit (0 = one weighted fit). Every point already lies within the
  /// completion band, so a pass removes almost nothing: 0 and 1 give identical frame-level
  /// results on apartment / l_room / room, and 0 costs one pass over the points less.
  int refit_irls_passes = 0;
  double refit_cut_sigmas = 2.5;       ///< A robust pass drops points beyond this many sigma(z).
  bool reject_free_top_walls = true;   ///< Run the free-top test on walls.
  double top_gap_angle_deg = 0.6548;   ///< Most ambiguous pixels crossed above the top edge, as
                                       ///< an angle of view, degrees (6 px at f 525).
  double max_walk_angle_deg = 2.6174;  ///< Longest walk up from the topmost pixel, degrees (24 px
                                       ///< at f 525).
  double top_margin_m = 0.15;          ///< "Behind": beyond the continued plane by this.
  double max_free_top_fraction = 0.5;  ///< Reject when more of the decided columns are free.
  double min_top_width_deg = 1.7456;   ///< Decided columns must span this angle of view (columns
                                       ///< x inlier stride; 8 columns of 2 px at f 525).
  double min_decided_fraction = 0.3;   ///< ... and this share of the columns it spans.
  double max_roll_deg = 30.0;          ///< Test only when image up is within this of world up.
  bool reject_furniture_height_walls = true;  ///< Run FurnitureTopTest on walls.
  double furniture_max_top_m = 1.5;  ///< A visible top edge below this height above the floor...
  double furniture_surface_tol_m = 0.15;   ///< ... with an up-facing horizontal plane within this
                                           ///< of its height ...
  double furniture_surface_reach_m = 1.0;  ///< ... and within this of the wall's plane, metres.
  bool complete_floor_from_track = true;   ///< Posed: complete the floor from the tracked floor
                                           ///< (CompleteFloorFromTrack), in every segmenter mode.
  double track_band_m = 0.03;  ///< ... within this of the tracked floor at least (pose error and
                               ///< depth distortion of a few cm), metres.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("CompletionConfig.") + what);
    };
    if (!(sigma_factor > 0.0)) fail("sigma_factor: must be > 0");
    if (!(min_band_m > 0.0)) fail("min_band_m: must be > 0");
    if (!(max_band_m >= min_band_m)) fail("max_band_m: must be >= min_band_m");
    if (!(max_refit_angle_deg > 0.0 && max_refit_angle_deg < 90.0))
      fail("max_refit_angle_deg: must be in (0, 90)");
    if (refit_irls_passes < 0) fail("refit_irls_passes: must be >= 0");
    if (!(refit_cut_sigmas > 0.0)) fail("refit_cut_sigmas: must be > 0");
    if (!(top_gap_angle_deg > 0.0 && top_gap_angle_deg < 45.0))
      fail("top_gap_angle_deg: must be in (0, 45)");
    if (!(max_walk_angle_deg > 0.0 && max_walk_angle_deg < 45.0))
      fail("max_walk_angle_deg: must be in (0, 45)");
    if (!(top_margin_m > 0.0)) fail("top_margin_m: must be > 0");
    if (!(max_free_top_fraction > 0.0 && max_free_top_fraction <= 1.0))
      fail("max_free_top_fraction: must be in (0, 1]");
    if (!(min_top_width_deg > 0.0 && min_top_width_deg < 90.0))
      fail("min_top_width_deg: must be in (0, 90)");
    if (!(min_decided_fraction >= 0.0 && min_decided_fraction <= 1.0))
      fail("min_decided_fraction: must be in [0, 1]");
    if (!(max_roll_deg > 0.0 && max_roll_deg <= 90.0)) fail("max_roll_deg: must be in (0, 90]");
    if (!(furniture_max_top_m > 0.0 && furniture_max_top_m < 5.0))
      fail("furniture_max_top_m: must be in (0, 5) m");
    if (!(furniture_surface_tol_m > 0.0 && furniture_surface_reach_m > 0.0))
      fail("furniture_surface_tol_m / furniture_surface_reach_m: must be > 0");
    if (!(track_band_m >= 0.0 && track_band_m <= max_band_m))
      fail("track_band_m: must be in [0, max_band_m]");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("enabled", self.enabled);
    v("sigma_factor", self.sigma_factor);
    v("min_band_m", self.min_band_m);
    v("max_band_m", self.max_band_m);
    v("refit_planes", self.refit_planes);
    v("max_refit_angle_deg", self.max_refit_angle_deg);
    v("refit_irls_passes", self.refit_irls_passes);
    v("refit_cut_sigmas", self.refit_cut_sigmas);
    v("reject_free_top_walls", self.reject_free_top_walls);
    v("top_gap_angle_deg", self.top_gap_angle_deg);
    v("max_walk_angle_deg", self.max_walk_angle_deg);
    v("top_margin_m", self.top_margin_m);
    v("max_free_top_fraction", self.max_free_top_fraction);
    v("min_top_width_deg", self.min_top_width_deg);
    v("min_decided_fraction", self.min_decided_fraction);
    v("max_roll_deg", self.max_roll_deg);
    v("reject_furniture_height_walls", self.reject_furniture_height_walls);
    v("furniture_max_top_m", self.furniture_max_top_m);
    v("furniture_surface_tol_m", self.furniture_surface_tol_m);
    v("furniture_surface_reach_m", self.furniture_surface_reach_m);
    v("complete_floor_from_track", self.complete_floor_from_track);
    v("track_band_m", self.track_band_m);
  }
};

/// What the free-top test saw above a wall's top edge.
enum class TopEdge {
  kUnknown,    ///< Not decided: not a wall, the top edge out of view, or too few columns.
  kClosed,     ///< Ceiling or nearer surfaces above the edge: consistent with a room wall.
  kFree,       ///< Something behind the continued plane above the edge: not a room wall.
  kFurniture,  ///< The top edge is in view at furniture height, under an up-facing horizontal
               ///< surface at that height (a counter on cabinets, a desk): furniture.
};

/// Output of CompleteComponents().
struct CompletionResult {
  /// Per component (same order as the input): row-major pixel indices added to it, on the
  /// stride grid (u, v multiples of stride_px), disjoint from every geometric plane's inliers.
  std::vector<std::vector<int32_t>> pixels;
  std::vector<PlaneStats> stats;  ///< Per component: sums of the added points (camera, m).
  std::vector<TopEdge> top_edge;  ///< Per component: verdict of the free-top test.
};

/// Completes `components` (built on `planes`) with the pixels of `class_image` (SemanticClass per
/// pixel, the size of `depth`, else std::invalid_argument) that carry the component's label,
/// have a depth in the sensor's range and lie within the noise band of the component's
/// camera-frame plane. Pixels are visited on the grid of step `stride_px` (>= 1) starting at
/// (0, 0), the grid the detector's inliers lie on. An empty class image gives empty lists (no
/// completion; the free-top test still runs). `up_cam` is the unit up vector in the camera frame
/// (the free-top test needs image up close to it, see max_roll_deg). `sensor` gives sigma(z) and
/// the depth range.
/// Preconditions: config validated by the caller; plane indices of the components are valid.
CompletionResult CompleteComponents(const std::vector<DetectedPlane>& planes,
                                    const std::vector<Component>& components,
                                    const Image<uint8_t>& class_image, const DepthImage& depth,
                                    const PinholeCamera& camera, int stride_px,
                                    const Eigen::Vector3d& up_cam, const SensorConfig& sensor,
                                    const CompletionConfig& config);

/// The furniture-height test (issue: cabinets, counters and desks are not walls): a wall bounds
/// the room up to the ceiling, so its visible top edge is at the ceiling or out of view. A
/// "wall" whose top edge is in view (in most of its columns the topmost pixel is not at the image
/// top) below furniture_max_top_m above the floor, with an up-facing horizontal plane of `planes`
/// within furniture_surface_tol_m of that height and within furniture_surface_reach_m of its plane
/// (the counter top it carries, a desk top), is furniture: its top_edge becomes kFurniture. The
/// free-top test cannot see this when the counter overhangs the front (the walk up meets the
/// counter's edge, nearer than the front: "closed"). The other evidence, needed when the top
/// surface is not among `planes` (far, or seen edge-on) and valid at any height (a wardrobe):
/// the wall it stands against, i.e. a parallel wall component behind the front's centroid by
/// more than furniture_surface_tol_m plus three sigma of two depth measurements
/// (`sensor.depth_noise`) and by at most furniture_surface_reach_m, higher by more than the
/// tolerance, and seen above the front's top edge in most of its columns: the front's top edge
/// is then real, not where an occluder cuts a wall off. The top edge height is the 95th percentile
/// of the heights (along `up_cam`) of the component's inliers and completed pixels.
/// `floor_height_cam_m` is the floor's height relative to the camera centre along `up_cam` (< 0);
/// without it nothing is decided. Runs after CompleteComponents on its result.
void FurnitureTopTest(const std::vector<DetectedPlane>& planes,
                      const std::vector<Component>& components, const DepthImage& depth,
                      const PinholeCamera& camera, int stride_px, const Eigen::Vector3d& up_cam,
                      std::optional<double> floor_height_cam_m, const SensorConfig& sensor,
                      const CompletionConfig& config, CompletionResult* result);

/// Before completion, with the sequence's floor (posed frames, FloorTracker): the pieces of the
/// tracked floor `tracked_floor_cam` (camera frame) that validation dropped (a far piece tilted
/// by depth distortion, one measured off the floor height) and the other floor components on it
/// join the largest floor component within max_refit_angle_deg of it. A piece: not labelled
/// wall, normal within max_refit_angle_deg of the tracked floor, centroid within
/// max(track_band_m, the noise band). Their rejections are removed from `rejected`. Without a
/// floor component, the largest such piece becomes one (world plane from `T_world_camera`).
/// Components stay sorted by plane_index.
void AbsorbTrackedFloorPieces(const std::vector<DetectedPlane>& planes,
                              const Plane& tracked_floor_cam, const SensorConfig& sensor,
                              const CompletionConfig& config,
                              const std::optional<Eigen::Isometry3d>& T_world_camera,
                              std::vector<Component>* components,
                              std::vector<RejectedPlane>* rejected);

/// Completion of the floor from the sequence's floor (posed frames, FloorTracker): the floor
/// of a frame is often seen in pieces (between chair legs, a strip behind a table) that the
/// detector reports as small planes tilted by several degrees, or not at all; the tracked floor
/// `tracked_floor_cam` (camera frame) says where the frame's floor pixels are. Every pixel of
/// the stride grid that no plane claimed and no completion took, with a depth in the sensor's
/// range, within max(track_band_m, the noise band) of the tracked floor, joins the largest floor
/// component within max_refit_angle_deg of it (appended to `result`, which CompleteComponents
/// filled); RefitCompletedComponent then fits the frame's own floor to all of them. Nothing
/// happens without such a component or with complete_floor_from_track off.
void CompleteFloorFromTrack(const std::vector<DetectedPlane>& planes,
                            const std::vector<Component>& components,
                            const Plane& tracked_floor_cam, const DepthImage& depth,
                            const PinholeCamera& camera, int stride_px, const SensorConfig& sensor,
                            const CompletionConfig& config, CompletionResult* result);

/// A component's plane refitted over its whole visible extent.
struct ComponentRefit {
  Plane plane_cam;                                         ///< Canonical camera-frame plane.
  Eigen::Vector3d centroid_cam = Eigen::Vector3d::Zero();  ///< Mean of the points, metres.
};

/// The completion refit (refit_planes): the maximum-likelihood plane (RefitWeighted, every point
/// weighted by 1 / sigma(z)^2, refit_irls_passes robust passes cutting at refit_cut_sigmas
/// sigma(z)) of the inlier pixels of the component's planes and its completed pixels (row-major
/// indices into `depth`, back-projected with `camera`): a far wall's plane from a few verified
/// cells is biased by centimetres to decimetres. std::nullopt when refit_planes is off, fewer
/// than 3 pixels were completed, or the refit turns the normal by more than
/// max_refit_angle_deg (keep the old plane).
std::optional<ComponentRefit> RefitCompletedComponent(
    const std::vector<DetectedPlane>& planes, const Component& component, const DepthImage& depth,
    const PinholeCamera& camera, const SensorConfig& sensor, const CompletionConfig& config);

/// Components and rejections after stage 4b.
struct FinishedComponents {
  std::vector<Component> kept;          ///< Completed and refitted components.
  std::vector<RejectedPlane> rejected;  ///< The planes of the walls dropped by the free-top test.
};

/// Stage 4b's verdicts applied: a wall whose top edge is free or at furniture height
/// (completed.top_edge: kWallFreeTop / kWallFurnitureTop) or that
/// `seen_free` marks (1 per component: the free-top memory's verdict, free_top_memory.hpp) is
/// dropped, each of its planes rejected as kWallFreeTop / kWallFreeTopSeen; every other
/// component takes its completed pixels and, when RefitCompletedComponent gives one, the refitted
/// plane (and world plane when `T_world_camera` is given). Preconditions: `completed` and
/// `seen_free` have one entry per component.
FinishedComponents ApplyCompletion(const std::vector<DetectedPlane>& planes,
                                   std::vector<Component> components, CompletionResult completed,
                                   const std::vector<uint8_t>& seen_free, const DepthImage& depth,
                                   const PinholeCamera& camera,
                                   const std::optional<Eigen::Isometry3d>& T_world_camera,
                                   const SensorConfig& sensor, const CompletionConfig& config);

}  // namespace strux::components

namespace strux {
template <>
struct EnumNames<components::TopEdge> {
  using T = components::TopEdge;
  static constexpr std::array<std::pair<T, const char*>, 4> kTable{{{T::kUnknown, "unknown"},
                                                                    {T::kClosed, "closed"},
                                                                    {T::kFree, "free"},
                                                                    {T::kFurniture, "furniture"}}};
};
}  // namespace strux
