#pragma once
/// \file free_top_memory.hpp
/// Sequence memory of the free-top test (completion.hpp), in the world frame. The test can only
/// judge a "wall" whose top edge is in view; close to a cupboard the camera sees its front from
/// the floor to beyond the top of the image, and the segmentation may still call it wall. With
/// poses, the verdicts of earlier views carry over: every wall of a posed frame is a view of a
/// vertical world surface (a plane and its extent along the horizontal), views of one surface
/// are accumulated (free-top and closed-top counts), and a wall whose top edge is not in view is
/// rejected when its surface was seen with a free top more often than with a closed one.
/// Deterministic: Update must be called in frame order (the pipeline's Combine does).

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "strux/components/completion.hpp"
#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::components {

/// Configuration of FreeTopMemory.
struct FreeTopMemoryConfig {
  bool enabled = true;         ///< Carry free-top verdicts across posed frames.
  double angle_tol_deg = 6.0;  ///< One surface: world normals within this angle, degrees.
  double offset_tol_m = 0.10;  ///< One surface: world offsets within this distance, metres.
  double gap_tol_m = 0.30;     ///< One surface: extents along the wall overlap or are this close.
  int min_free_views = 2;      ///< Reject an undecided wall after this many free-top views ...
  double max_closed_ratio = 0.5;  ///< ... when closed-top views are at most this share of them.
  int max_surfaces = 1024;        ///< Memory bound; the surface seen longest ago is dropped.

  void Validate() const {
    if (!(angle_tol_deg > 0.0 && angle_tol_deg < 90.0 && offset_tol_m > 0.0 && gap_tol_m >= 0.0))
      throw std::invalid_argument(
          "FreeTopMemoryConfig: need angle_tol_deg in (0, 90), offset_tol_m > 0, gap_tol_m >= 0");
    if (!(min_free_views >= 1 && max_closed_ratio >= 0.0 && max_surfaces >= 1))
      throw std::invalid_argument(
          "FreeTopMemoryConfig: need min_free_views >= 1, max_closed_ratio >= 0, "
          "max_surfaces >= 1");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("enabled", self.enabled);
    v("angle_tol_deg", self.angle_tol_deg);
    v("offset_tol_m", self.offset_tol_m);
    v("gap_tol_m", self.gap_tol_m);
    v("min_free_views", self.min_free_views);
    v("max_closed_ratio", self.max_closed_ratio);
    v("max_surfaces", self.max_surfaces);
  }
};

/// One wall of one posed frame as the memory sees it.
struct WallView {
  Plane plane_world;                                      ///< The wall's plane, world frame.
  Eigen::Vector3d end_a_world = Eigen::Vector3d::Zero();  ///< Extreme inlier points along the
  Eigen::Vector3d end_b_world = Eigen::Vector3d::Zero();  ///< wall's horizontal, world, metres.
  TopEdge top = TopEdge::kUnknown;                        ///< This frame's free-top verdict.
};

/// Builds the view of a wall from its inlier pixels (row-major indices into `depth`, invalid
/// depths skipped): the extreme points along the horizontal direction of `plane_cam` (up x n),
/// in the world frame. `up_world` is unit up in the world frame. std::nullopt when no pixel has
/// a valid depth or the plane is horizontal.
std::optional<WallView> MakeWallView(const Plane& plane_cam, const std::vector<int32_t>& pixels,
                                     const DepthImage& depth, const PinholeCamera& camera,
                                     const Eigen::Isometry3d& T_world_camera,
                                     const Eigen::Vector3d& up_world, TopEdge top);

/// Output of FreeTopMemory::Update.
struct FreeTopMemoryResult {
  /// Per view: 1 = its top edge was not judged in this frame, but its surface was seen with a
  /// free top before (reject it as RejectReason::kWallFreeTopSeen).
  std::vector<uint8_t> reject;
};

/// World-frame memory of free-top verdicts (see the file comment).
class FreeTopMemory {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit FreeTopMemory(const FreeTopMemoryConfig& config);
  /// Judges the views of one posed frame by the memory, then folds in their verdicts (views with
  /// kUnknown only refresh the surface's extent). `up_world` is unit up in the world frame.
  FreeTopMemoryResult Update(const std::vector<WallView>& views, const Eigen::Vector3d& up_world);
  /// Forgets the sequence.
  void Reset() {
    surfaces_.clear();
    tick_ = 0;
  }
  /// Number of remembered surfaces.
  size_t size() const { return surfaces_.size(); }

 private:
  struct Surface {
    Plane plane_world;       ///< Running mean plane (weighted by views).
    double along_min = 0.0;  ///< Extent along `along_dir`, metres.
    double along_max = 0.0;
    Eigen::Vector3d along_dir = Eigen::Vector3d::UnitX();  ///< up x normal, unit.
    int views = 0;                                         ///< Views folded in.
    int free_views = 0;                                    ///< Views with a free top.
    int closed_views = 0;                                  ///< Views with a closed top.
    uint64_t last_seen = 0;                                ///< Update tick of the last view.
  };
  int Match(const WallView& view) const;

  FreeTopMemoryConfig config_;
  std::vector<Surface> surfaces_;
  uint64_t tick_ = 0;
};

}  // namespace strux::components
