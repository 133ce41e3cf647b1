#pragma once
/// \file component_map.hpp
/// The persistent building map: per-frame observations (world frame) associated into map
/// components, one per physical plane (all wall pieces on one infinite plane facing one way;
/// one floor plane however far apart its pieces), with their extents, temporal evidence and
/// the keyframes that saw them.
///
/// Per frame: select a keyframe, associate every observation (accepted pieces grow or create a
/// component of their label; rejected planes and accepted pieces of another label only vote on
/// the component they match), count label votes and "should have been seen but was not", and
/// every reassociate_every_frames frames merge components that turned out to be one. Planes are
/// refined from accumulated statistics only; memory per component is bounded (segments.hpp).
/// Single-threaded; no I/O.

#include <Eigen/Geometry>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strux/mapping/association.hpp"
#include "strux/mapping/evidence.hpp"
#include "strux/mapping/map_types.hpp"
#include "strux/mapping/segments.hpp"

namespace strux::mapping {

/// Configuration of ComponentMap.
struct ComponentMapConfig {
  AssociationConfig association;            ///< Plane association test.
  SegmentConfig segments;                   ///< Extent union and memory bounds.
  EvidenceConfig evidence;                  ///< Visibility test and output filter.
  double keyframe_min_translation_m = 0.5;  ///< New keyframe past this translation, metres ...
  double keyframe_min_rotation_deg = 20.0;  ///< ... or this rotation from the last, degrees.
  int reassociate_every_frames = 30;        ///< Merge pass period in frames (0: only explicit).

  /// Throws std::invalid_argument naming the first bad field (nested ones included).
  void Validate() const {
    association.Validate();
    segments.Validate();
    evidence.Validate();
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("ComponentMapConfig.") + what);
    };
    if (!(keyframe_min_translation_m >= 0.0)) fail("keyframe_min_translation_m: must be >= 0 m");
    if (!(keyframe_min_rotation_deg >= 0.0 && keyframe_min_rotation_deg <= 180.0))
      fail("keyframe_min_rotation_deg: must be in [0, 180]");
    if (reassociate_every_frames < 0) fail("reassociate_every_frames: must be >= 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("association", self.association);
    v("segments", self.segments);
    v("evidence", self.evidence);
    v("keyframe_min_translation_m", self.keyframe_min_translation_m);
    v("keyframe_min_rotation_deg", self.keyframe_min_rotation_deg);
    v("reassociate_every_frames", self.reassociate_every_frames);
  }
};

/// (old id, surviving id) of a merge of two map components.
using ComponentMerge = std::pair<int, int>;

/// The building map's components (see the file comment).
class ComponentMap {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit ComponentMap(ComponentMapConfig config = {});

  /// Adds one posed frame (observations in the world frame, unit normals). Returns, per
  /// observation of `frame`, the id of the component an accepted observation created or grew
  /// (after any merge of this update), -1 for rejected planes and votes. When `merges` is given
  /// it receives the merges this update made (empty unless a reassociation pass ran).
  std::vector<int> Update(const FrameObservations& frame,
                          std::vector<ComponentMerge>* merges = nullptr);

  /// Merges components of one label that now pass the association test against each other
  /// (the older id survives); returns the merges, surviving ids already resolved.
  std::vector<ComponentMerge> Reassociate();

  /// End of a sequence: a last reassociation pass (its merges are returned).
  std::vector<ComponentMerge> Finish() { return Reassociate(); }

  /// The live id that `id` became through merges (itself when live); -1 for ids never issued.
  int Resolve(int id) const;

  /// The live component `id` resolves to, or nullptr.
  const MapComponent* Find(int id) const;

  /// Offset spread (1 sigma) of component `id`'s observations about its plane, metres; the
  /// association tolerance uses it. 0 for an unknown id.
  double OffsetSigma(int id) const;

  /// All live components in id order (merged-away ones removed), including unreliable ones;
  /// `valid` is the output filter's verdict as of the last update.
  const std::vector<MapComponent>& components() const { return components_; }

  /// The map's output: the live components that pass the evidence filter.
  std::vector<MapComponent> ReliableComponents() const;

  /// Keyframes in order; MapComponent::keyframes index into this.
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }

  /// Running mean of the frames' up directions (unit, world; +Z before the first frame).
  Eigen::Vector3d up_world() const { return up_; }

  /// Number of frames added.
  size_t frames() const { return frames_; }

  /// The validated configuration.
  const ComponentMapConfig& config() const { return config_; }

 private:
  /// Per-component bookkeeping that is not part of the shared MapComponent.
  struct Track {
    double offset_sq_sum_m2 = 0.0;  ///< Sum of squared offsets of matched observations.
    double offset_count = 0.0;      ///< Number of terms in it.
    long observed_stamp = -1;       ///< Last update (frames_ count) that observed it.
    long voted_stamp = -1;          ///< Last update in which another label / rejection hit it.
  };

  void UpdateUp(const Eigen::Vector3d& up);
  void SelectKeyframe(const FrameObservations& frame);
  std::vector<int> AssociateObservations(const FrameObservations& frame);
  int BestMatch(const Observation& obs, const Eigen::Vector3d& centroid, bool same_label) const;
  int CreateComponent(const Observation& obs, const Eigen::Vector3d& centroid, size_t frame);
  void GrowComponent(size_t index, const Observation& obs, const Eigen::Vector3d& centroid,
                     size_t frame);
  void MarkObserved(size_t index, size_t frame);
  void RefinePlane(MapComponent& comp) const;
  void CountEvidence(const FrameObservations& frame);
  void Absorb(size_t survivor, size_t absorbed);
  void RefreshValidity();
  double Sigma(size_t index) const;
  long stamp() const { return static_cast<long>(frames_); }

  ComponentMapConfig config_;
  std::vector<MapComponent> components_;  ///< Live components, ascending id.
  std::vector<Track> tracks_;             ///< Parallel to components_.
  mutable std::vector<int> parent_;       ///< Alias table by id (path-compressed in Resolve).
  std::vector<Keyframe> keyframes_;
  Eigen::Vector3d up_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitZ();
  size_t frames_ = 0;
  double cos_max_angle_ = 1.0;  ///< cos(association.max_angle_deg), for the pre-filter.
};

}  // namespace strux::mapping
