#pragma once
/// \file ground_truth.hpp
/// Ground truth of a synthetic scene (the content of `scene.json`, docs/formats.md) and the
/// per-frame evaluation helpers built on it: which building components a frame sees (from its
/// instance image), their planes in the camera frame (from the ground-truth pose), and the
/// matching of detected camera-frame planes against them.
///
/// Core code: Eigen + std only. Reading scene.json and instance PNGs lives in
/// synth/ground_truth_io.hpp (target strux::synth_io).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strux/geometry/config.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::synth {

/// Semantic classes the simulator renders; the values are NYU40 class ids (label images).
enum class SemanticClass : uint8_t {
  kNone = 0,      ///< No depth / nothing seen.
  kWall = 1,      ///< Building wall.
  kFloor = 2,     ///< Building floor.
  kCabinet = 3,   ///< Cupboards, kitchen cabinets (lower, upper, tall units).
  kBed = 4,       ///< Bed, sofa-like low boxes.
  kChair = 5,     ///< Chairs, stools.
  kTable = 7,     ///< Tables, desks.
  kDoor = 8,      ///< Closed door leaves.
  kWindow = 9,    ///< Glass (renders no depth).
  kCounter = 12,  ///< Kitchen counter tops.
  kShelves = 15,  ///< Bookcases and wall shelves (boards and side panels).
  kCeiling = 22,  ///< Building ceiling.
  kOther = 40,    ///< Anything else.
};

/// One rendered planar polygon (furniture included).
struct GtSurface {
  int id = 0;                                  ///< Instance id (>= 1), value in instance/ images.
  SemanticClass cls = SemanticClass::kOther;   ///< Semantic class (label/ images hold its id).
  Plane plane_world;                           ///< Plane, normal toward the free space it faces.
  std::vector<Eigen::Vector3d> polygon_world;  ///< Vertices in order, world frame, metres.
  int plane_id = -1;      ///< Infinite building plane it lies on, -1 for non-building surfaces.
  int component_id = -1;  ///< Building component it belongs to, -1 for non-building surfaces.
};

/// A building component: one wall segment side, one floor region, one ceiling region, or one
/// glass pane.
struct GtComponent {
  int id = 0;                    ///< Component id (>= 0).
  std::string type;              ///< "wall" | "floor" | "ceiling" | "window".
  int plane_id = -1;             ///< Infinite plane (index into GroundTruthScene::planes).
  std::vector<int> surface_ids;  ///< Surfaces that make up the component.
  bool curved = false;  ///< A facet of a curved (arc) wall: the wall is not planar, so the facet
                        ///< is no planar component of its own (evaluation: "don't care").
};

/// A room or corridor.
struct GtRoom {
  int id = 0;                                  ///< Room id (>= 0).
  std::string name;                            ///< Name from the scene description.
  std::string type;                            ///< "room" | "corridor".
  std::vector<int> wall_ids;                   ///< Wall components facing into the room.
  std::vector<Eigen::Vector2d> floor_polygon;  ///< Floor outline (x, y) in metres, world frame.
  int floor_id = -1;                           ///< Floor component of the room.
  int ceiling_id = -1;                         ///< Ceiling component of the room.
};

/// The whole ground truth of a scene (scene.json).
struct GroundTruthScene {
  std::string preset;  ///< Preset name, or the scene description's name for user scenes.
  uint64_t seed = 0;   ///< Seed the scene was generated with.
  Eigen::Vector3d gravity_world = -Eigen::Vector3d::UnitZ();  ///< Unit gravity, world frame.
  std::vector<Plane> planes;            ///< Infinite building planes; index == plane id.
  std::vector<GtSurface> surfaces;      ///< Every rendered surface (index != id: use Surface()).
  std::vector<GtComponent> components;  ///< Building components; index == component id.
  std::vector<GtRoom> rooms;            ///< Rooms and corridors; index == room id.

  /// The surface with instance id `id`, or nullptr.
  const GtSurface* Surface(int id) const;
  /// Throws std::invalid_argument when ids are not dense/consistent (index == id for planes,
  /// components and rooms; every referenced id exists).
  void Validate() const;
};

/// Per-pixel count of the instance ids in `instance` grouped by building component.
/// Returns (component_id, pixel count) for every component with at least one pixel, ascending id.
std::vector<std::pair<int, int>> ComponentPixelCounts(const GroundTruthScene& scene,
                                                      const Image<uint16_t>& instance);

/// A building component seen in one frame.
struct VisibleComponent {
  int component_id = 0;  ///< Component id.
  std::string type;      ///< Component type ("wall", "floor", "ceiling").
  int pixels = 0;        ///< Pixels of the component in the instance image.
  Plane plane_cam;       ///< Its infinite plane in the camera frame, canonical (d >= 0).
  bool curved = false;   ///< GtComponent::curved.
};

/// Components with at least `min_pixels` pixels in `instance`, their planes moved into the
/// camera frame with `T_world_camera` (camera-to-world, metres) and oriented toward the camera.
/// `types` filters by component type (empty = all types). Sorted by descending pixel count.
std::vector<VisibleComponent> VisibleComponents(const GroundTruthScene& scene,
                                                const Image<uint16_t>& instance,
                                                const Eigen::Isometry3d& T_world_camera,
                                                int min_pixels,
                                                const std::vector<std::string>& types = {});

/// Tolerances for matching detected planes to ground-truth components.
struct PlaneMatchConfig {
  double angle_tol_deg = 10.0;  ///< Max angle between the normals, degrees.
  double offset_tol_m = 0.10;   ///< Max difference of the camera-frame offsets d, metres.
  int min_pixels = 1000;        ///< A component counts as visible with at least this many pixels.
  double min_overlap = 0.0;     ///< Min fraction of the plane's inliers on the component's
                                ///< pixels (0 = plane parameters only).
  std::vector<std::string> types{"wall", "floor"};  ///< Component types to evaluate.

  /// Throws std::invalid_argument for negative tolerances or an overlap outside [0, 1].
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("angle_tol_deg", self.angle_tol_deg);
    v("offset_tol_m", self.offset_tol_m);
    v("min_pixels", self.min_pixels);
    v("min_overlap", self.min_overlap);
    v("types", self.types);
  }
};

/// The outcome for one visible ground-truth component.
struct ComponentMatch {
  VisibleComponent gt;      ///< The visible component.
  int detected_index = -1;  ///< Index into the detected planes, -1 when none matched.
  double angle_deg = 0.0;   ///< Normal angle to the matched plane, degrees (0 when none).
  double offset_m = 0.0;    ///< |d_detected - d_gt|, metres (0 when none).
  double overlap = 0.0;     ///< Fraction of the matched plane's inliers on the component.
};

/// Per-frame matching result.
struct FrameMatchResult {
  std::vector<ComponentMatch> components;  ///< One entry per visible component (pixels desc).
  int visible = 0;                         ///< Visible components evaluated.
  int matched = 0;                         ///< Of those, matched by a detected plane.
  std::vector<int> detected_to_component;  ///< Per detected plane: best component id or -1.
};

/// Matches detected planes (canonical, camera frame) to the visible ground-truth components of
/// one frame: a component is matched when some plane has its normal within angle_tol_deg and its
/// offset within offset_tol_m of the component's camera-frame plane (and, when min_overlap > 0,
/// at least that fraction of the plane's inliers on the component's pixels). Several coplanar
/// components (the wall either side of a door) may be matched by the same plane; among
/// candidates the closest in angle + offset wins. Precondition: `instance` has the size the
/// inlier indices refer to.
FrameMatchResult MatchPlanesToGroundTruth(const GroundTruthScene& scene,
                                          const Image<uint16_t>& instance,
                                          const Eigen::Isometry3d& T_world_camera,
                                          const std::vector<DetectedPlane>& detected,
                                          const PlaneMatchConfig& config = {});

}  // namespace strux::synth

namespace strux {
template <>
struct EnumNames<synth::SemanticClass> {
  static constexpr std::array<std::pair<synth::SemanticClass, const char*>, 13> kTable{{
      {synth::SemanticClass::kNone, "none"},
      {synth::SemanticClass::kWall, "wall"},
      {synth::SemanticClass::kFloor, "floor"},
      {synth::SemanticClass::kCabinet, "cabinet"},
      {synth::SemanticClass::kBed, "bed"},
      {synth::SemanticClass::kChair, "chair"},
      {synth::SemanticClass::kTable, "table"},
      {synth::SemanticClass::kDoor, "door"},
      {synth::SemanticClass::kWindow, "window"},
      {synth::SemanticClass::kCounter, "counter"},
      {synth::SemanticClass::kShelves, "shelves"},
      {synth::SemanticClass::kCeiling, "ceiling"},
      {synth::SemanticClass::kOther, "other"},
  }};
};
}  // namespace strux
