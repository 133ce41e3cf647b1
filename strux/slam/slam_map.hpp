#pragma once
/// \file slam_map.hpp
/// The SLAM's map: keyframes (posed feature frames), map points (3D points with a descriptor and
/// the keyframes that observe them) and plane landmarks (the building's walls and floors, one per
/// map component of strux::mapping). Ids are indices and never reused: a culled point or
/// keyframe is flagged `bad`, so that ids held elsewhere stay valid. Not thread-safe: the SLAM
/// runtime guards it with one mutex.

#include <Eigen/Geometry>
#include <cstddef>
#include <utility>
#include <vector>

#include "strux/geometry/plane.hpp"
#include "strux/slam/features.hpp"

namespace strux::slam {

/// The label of a plane landmark (the building classes the SLAM constrains).
enum class PlaneKind { kWall, kFloor };

/// A 3D point of the map.
struct MapPoint {
  int id = -1;                                        ///< Index in SlamMap::points().
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< Position, world frame, metres.
  Descriptor descriptor{};                            ///< Representative descriptor.
  std::vector<std::pair<int, int>> observations;      ///< (keyframe id, keypoint index).
  int first_keyframe = -1;                            ///< Keyframe that created it.
  int visible = 1;    ///< Frames in whose view it was predicted to be.
  int found = 1;      ///< Frames in which it was matched.
  int plane_id = -1;  ///< Plane landmark it lies on (a keypoint inside a component), or -1.
  bool bad = false;   ///< Culled.
};

/// One observation of a plane landmark by a keyframe (a building component of that frame).
struct PlaneSighting {
  int plane_id = -1;                  ///< Plane landmark (= map component id).
  PlaneKind kind = PlaneKind::kWall;  ///< Its class.
  Plane plane_cam;                    ///< The component's plane, camera frame.
  double sigma_normal_rad = 0.01;     ///< Normal uncertainty (1 sigma), radians.
  double sigma_offset_m = 0.01;       ///< Offset uncertainty (1 sigma), metres.
};

/// A plane landmark: a wall or floor of the building.
struct PlaneLandmark {
  int id = -1;  ///< Map component id (strux::mapping), also the index here.
  PlaneKind kind = PlaneKind::kWall;
  Plane plane_world;         ///< Current estimate, world frame, canonical form.
  int sightings = 0;         ///< Keyframes that observed it.
  bool initialised = false;  ///< plane_world holds an estimate.
};

/// A keyframe: a frame kept in the map with its features and pose.
struct Keyframe {
  int id = -1;                                                       ///< Index in keyframes().
  size_t frame_index = 0;                                            ///< Frame of the sequence.
  double timestamp = 0.0;                                            ///< Seconds.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< Camera to world.
  FeatureFrame features;                                             ///< Its features.
  std::vector<int> point_of_keypoint;  ///< Map point id per keypoint, -1 when none.
  std::vector<PlaneSighting> planes;   ///< Building components it observed.
  std::vector<int> plane_of_keypoint;  ///< Plane landmark whose component mask holds the
                                       ///< keypoint, -1 when none (empty: no masks known).
  bool bad = false;                    ///< Culled as redundant.
};

/// Keyframes, points and plane landmarks (see the file comment).
class SlamMap {
 public:
  /// Adds `keyframe` (its id is assigned) and returns its id. Observations of the points its
  /// point_of_keypoint names are recorded on those points.
  int AddKeyframe(Keyframe keyframe);
  /// Adds a point observed by keypoint `keypoint` of keyframe `keyframe_id`; returns its id.
  int AddPoint(const Eigen::Vector3d& p_world, const Descriptor& descriptor, int keyframe_id,
               int keypoint);
  /// Records that keypoint `keypoint` of keyframe `keyframe_id` observes point `point_id`.
  void AddObservation(int point_id, int keyframe_id, int keypoint);
  /// Flags point `point_id` bad and removes it from its keyframes.
  void ErasePoint(int point_id);
  /// The plane landmark with map component id `id`, created (uninitialised) when new.
  PlaneLandmark& PlaneLandmarkOf(int id, PlaneKind kind);

  /// Re-association of building components: plane landmark `from` is the same plane as `into`;
  /// its sightings and points move to `into` and `from` is left uninitialised.
  void MergePlane(int from, int into);

  /// Keyframes sharing at least `min_shared` points with `keyframe_id`, most shared first.
  std::vector<std::pair<int, int>> CovisibleKeyframes(int keyframe_id, int min_shared) const;
  /// Good points observed by any of `keyframe_ids`, each once.
  std::vector<int> PointsOf(const std::vector<int>& keyframe_ids) const;
  /// Good points of keyframe `keyframe_id` observed by at least `min_observations` keyframes.
  int TrackedPoints(int keyframe_id, int min_observations = 1) const;

  std::vector<Keyframe>& keyframes() { return keyframes_; }
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  std::vector<MapPoint>& points() { return points_; }
  const std::vector<MapPoint>& points() const { return points_; }
  std::vector<PlaneLandmark>& planes() { return planes_; }
  const std::vector<PlaneLandmark>& planes() const { return planes_; }
  /// Good (not culled) points.
  size_t GoodPoints() const;

 private:
  std::vector<Keyframe> keyframes_;
  std::vector<MapPoint> points_;
  std::vector<PlaneLandmark> planes_;
};

}  // namespace strux::slam
