#pragma once
/// \file gravity.hpp
/// Gravity (up) over a sequence when the dataset does not give it.
///
/// The per-frame estimate (EstimateUp) trusts the camera -y axis as a prior: with the camera
/// rolled by 45 deg and pitched by 60 deg, true up is ~70 deg from camera -y while a side wall's
/// normal may be ~45 deg from it, so the per-frame estimate picks the wall and the desk becomes
/// a wall. GravityTracker uses two kinds of evidence that stay trustworthy at such tilts:
///
/// Posed frames (T_world_camera given): gravity is fixed in the world frame, so the world
/// normals of the large planes of all frames are accumulated (weight = plane area, capped at
/// max_plane_weight_m2) in clusters of nearby directions. Candidate ups are the cluster
/// directions and the cross products of pairs of heavy clusters; each is refined by the robust
/// iteration below and scored by the weight it explains as a rectangular room (horizontal
/// normals, and vertical normals parallel or perpendicular to the heaviest vertical one). In such
/// a room every room axis gets the same score, so among the candidates with at least
/// plausible_ratio of the best score the one nearest a prior is taken, and only if it is nearer
/// than every other plausible axis by init_margin_deg. The first prior is the carried up (below)
/// in the world, when there is one (it was found in views where it was unambiguous and the poses
/// have moved it exactly since; it must be within max_gate_deg): a hand-held walk can stay tilted
/// by 50-70 deg for seconds, and then the mean camera up is nearer a wall's axis than up. Without
/// it (and to replace an axis that stopped being plausible), the mean camera up of the sequence
/// (camera -y in the world, averaged over all posed frames: over a long sequence the roll and pitch
/// of single frames average out). The world estimate exists once min_support_m2 of weight agrees
/// with it over min_posed_frames frames; then it is only refined (another axis is taken only when
/// the current one stops being plausible), so one frame cannot flip it, and a frame's tilted planes
/// either fall outside the tolerance or weigh at most max_plane_weight_m2 against the whole
/// sequence.
///
/// Robust refinement (both modes): from a seed u, normals within plane_tol_deg of +-u are
/// horizontal (floors, desks: normal along up; ceilings: against it) and normals within
/// plane_tol_deg of perpendicular to u are vertical (walls); u becomes the unit vector that
/// maximises sum_h w cos^2 + sum_v w sin^2 (the top eigenvector of
/// sum_h w n n^T - sum_v w n n^T), and this repeats. Oblique planes take no part.
///
/// Unposed frames: the previous up, in the camera frame, is carried (with poses before the
/// world estimate exists, it is moved by the relative rotation, exactly). A frame replaces it
/// with its own estimate only on clear evidence: a large horizontal plane or two large
/// non-parallel walls, agreeing with each other within agree_tol_deg (when both carry a fifth of
/// the weight), and within a bounded change of the carried up (max_step_deg, growing by
/// step_growth_deg per frame without evidence, at most max_gate_deg < 45 deg, so a desk that is
/// horizontal for the carried up can never be taken for a wall, whatever the tilt). A change
/// beyond that bound is taken only when most of the frame's plane weight is oblique to the
/// carried up and the same unambiguous new estimate repeats over confirm_frames frames. Without
/// a carried up, a frame's estimate is unambiguous only when it is within init_max_tilt_deg of
/// camera -y and nearer to it by init_margin_deg than any other plausible axis (the camera -y
/// prior is trusted only where it cannot confuse up with a wall normal). The first such
/// estimate is then followed like a carried up (the same clear hypothesis within max_step_deg,
/// moved by the poses when there are any) and becomes the carried up after confirm_frames
/// frames, so the camera may tilt beyond init_max_tilt_deg meanwhile. Ambiguous views (a
/// strongly tilted camera seeing a desk or a corner) give camera -y with source kPrior, which
/// the caller should treat as "up unknown" (the pipeline labels nothing in that frame, or, with
/// label_when_up_unknown, estimates up from that frame alone, EstimateUp). Frames are otherwise
/// trusted as seen: the carried up lags the camera by the rotation since the last frame with
/// evidence.
///
/// Single-threaded; Update must be called in frame order. Core only (Eigen and std).

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strux/geometry/config.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::components {

/// Configuration of GravityTracker. Angles in degrees, areas in m^2.
struct GravityConfig {
  /// `none` without gravity: when neither the sequence nor this frame's view gives up
  /// (GravitySource::kPrior: no carried up and an ambiguous view, e.g. a tilted camera that sees
  /// a desk or a corner), label planes from the per-frame camera -y estimate anyway (true) or
  /// label nothing in that frame and reject its planes as up_unknown (false, the default: a
  /// missing label rather than a desk called wall). On eight tilted walks false removes every
  /// desk-as-wall and wall-as-floor at equal or better F1; on upright presets, the real kitchen
  /// and the shared single frames it changes nothing. Its cost: a single view that the tracker
  /// finds ambiguous although upright (a wall and cupboard fronts dominating a small floor) gets
  /// no labels without --gravity (docs/benchmarks.md).
  bool label_when_up_unknown = false;
  double min_plane_area_m2 = 0.25;        ///< Planes smaller than this (extent major x minor) are
                                          ///< not evidence of up, m^2.
  double max_plane_weight_m2 = 6.0;       ///< A plane's weight is its area capped at this, m^2.
  double plane_tol_deg = 10.0;            ///< Horizontal / vertical: normal within this of up /
                                          ///< of perpendicular to up, degrees.
  double wall_pair_min_angle_deg = 30.0;  ///< Two walls define up only when their normals are at
                                          ///< least this far from parallel, degrees.
  double agree_tol_deg = 8.0;       ///< One frame's horizontal planes and walls must agree on up
                                    ///< within this, degrees.
  double max_step_deg = 15.0;       ///< Largest change of the carried up taken from the next frame,
                                    ///< degrees ...
  double step_growth_deg = 5.0;     ///< ... growing by this per frame without evidence, degrees ...
  double max_gate_deg = 35.0;       ///< ... up to this, degrees (< 45: beyond, a wall's normal is
                                    ///< as near the carried up as the desk's).
  double init_max_tilt_deg = 35.0;  ///< Without a carried up, a frame's up must be within this
                                    ///< of camera -y, degrees ...
  double init_margin_deg = 20.0;    ///< ... and nearer to it by this than any other plausible
                                    ///< axis, degrees (also for the world estimate and the
                                    ///< mean camera up).
  int confirm_frames = 3;           ///< Consecutive frames with the same up that start (the
                                    ///< first unambiguous) or replace beyond the bound (each
                                    ///< unambiguous) the carried up.
  int max_carry_frames = 90;        ///< Unposed frames without evidence after which the carried
                                    ///< up is dropped.
  double cluster_angle_deg = 5.0;   ///< Posed: world normals within this share a cluster, deg.
  int max_clusters = 64;            ///< Posed: memory bound; the lightest cluster is dropped.
  double min_support_m2 = 5.0;      ///< Posed: the world up exists once this much weight agrees
                                    ///< with it, m^2 ...
  int min_posed_frames = 5;         ///< ... over at least this many posed frames.
  double plausible_ratio = 0.8;     ///< Candidate axes explaining at least this share of the
                                    ///< best candidate's weight compete on the prior.
  double prior_max_deg = 60.0;      ///< Posed: the world up is within this of the mean camera
                                    ///< up (camera -y in the world), degrees (of the carried
                                    ///< up when there is one: max_gate_deg).

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* field, const char* rule) {
      throw std::invalid_argument(std::string("GravityConfig.") + field + ": " + rule);
    };
    if (!(min_plane_area_m2 >= 0.0)) fail("min_plane_area_m2", "must be >= 0");
    if (!(max_plane_weight_m2 > 0.0)) fail("max_plane_weight_m2", "must be > 0");
    if (!(plane_tol_deg > 0.0 && plane_tol_deg < 30.0)) fail("plane_tol_deg", "must be in (0, 30)");
    if (!(wall_pair_min_angle_deg > 0.0 && wall_pair_min_angle_deg <= 90.0))
      fail("wall_pair_min_angle_deg", "must be in (0, 90]");
    if (!(agree_tol_deg > 0.0 && agree_tol_deg < 45.0)) fail("agree_tol_deg", "must be in (0, 45)");
    if (!(max_step_deg > 0.0 && max_step_deg < 45.0)) fail("max_step_deg", "must be in (0, 45)");
    if (!(step_growth_deg >= 0.0)) fail("step_growth_deg", "must be >= 0");
    if (!(max_gate_deg >= max_step_deg && max_gate_deg < 45.0))
      fail("max_gate_deg", "must be in [max_step_deg, 45)");
    if (!(init_max_tilt_deg > 0.0 && init_max_tilt_deg < 90.0))
      fail("init_max_tilt_deg", "must be in (0, 90)");
    if (!(init_margin_deg >= 0.0 && init_margin_deg < 90.0))
      fail("init_margin_deg", "must be in [0, 90)");
    if (!(confirm_frames >= 1)) fail("confirm_frames", "must be >= 1");
    if (!(max_carry_frames >= 0)) fail("max_carry_frames", "must be >= 0");
    if (!(cluster_angle_deg > 0.0 && cluster_angle_deg < plane_tol_deg))
      fail("cluster_angle_deg", "must be in (0, plane_tol_deg)");
    if (!(max_clusters >= 3)) fail("max_clusters", "must be >= 3");
    if (!(min_support_m2 > 0.0)) fail("min_support_m2", "must be > 0");
    if (!(min_posed_frames >= 1)) fail("min_posed_frames", "must be >= 1");
    if (!(plausible_ratio > 0.0 && plausible_ratio <= 1.0))
      fail("plausible_ratio", "must be in (0, 1]");
    if (!(prior_max_deg > 0.0 && prior_max_deg < 90.0)) fail("prior_max_deg", "must be in (0, 90)");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("min_plane_area_m2", self.min_plane_area_m2);
    v("max_plane_weight_m2", self.max_plane_weight_m2);
    v("plane_tol_deg", self.plane_tol_deg);
    v("wall_pair_min_angle_deg", self.wall_pair_min_angle_deg);
    v("agree_tol_deg", self.agree_tol_deg);
    v("max_step_deg", self.max_step_deg);
    v("step_growth_deg", self.step_growth_deg);
    v("max_gate_deg", self.max_gate_deg);
    v("init_max_tilt_deg", self.init_max_tilt_deg);
    v("init_margin_deg", self.init_margin_deg);
    v("confirm_frames", self.confirm_frames);
    v("max_carry_frames", self.max_carry_frames);
    v("cluster_angle_deg", self.cluster_angle_deg);
    v("max_clusters", self.max_clusters);
    v("min_support_m2", self.min_support_m2);
    v("min_posed_frames", self.min_posed_frames);
    v("plausible_ratio", self.plausible_ratio);
    v("prior_max_deg", self.prior_max_deg);
    v("label_when_up_unknown", self.label_when_up_unknown);
  }
};

/// Where a frame's up came from (the pipeline maps it onto UpSource; kPrior: EstimateUp).
enum class GravitySource {
  kWorld,    ///< The sequence's world-frame estimate through the pose (posed frames).
  kFloor,    ///< This frame's horizontal planes (floor, desk, ceiling), with its walls if any.
  kWalls,    ///< This frame's walls (two or more non-parallel).
  kCarried,  ///< The up carried from earlier frames (this frame had no clear evidence).
  kPrior,    ///< Camera -y: no trustworthy evidence yet; treat as "up unknown".
};

/// Up (= -gravity) of one frame.
struct GravityEstimate {
  Eigen::Vector3d up_cam = -Eigen::Vector3d::UnitY();  ///< Unit vector, camera frame.
  GravitySource source = GravitySource::kPrior;        ///< How it was found.
};

/// A unit plane normal and its weight (capped area, m^2): the evidence the tracker works on.
struct WeightedNormal {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit normal (frame of the caller).
  double weight = 0.0;                                ///< Weight, m^2.
};

/// Sequence state of gravity estimation (see the file comment for the method).
class GravityTracker {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit GravityTracker(const GravityConfig& config = {});

  /// Folds in one frame's planes (camera frame, canonical: normals toward the camera) and
  /// returns its up in the camera frame. `T_world_camera` is the frame's pose when known.
  GravityEstimate Update(const std::vector<DetectedPlane>& planes,
                         const std::optional<Eigen::Isometry3d>& T_world_camera);
  /// Forgets the sequence.
  void Reset();

  /// Unit up in the world frame of the poses, once enough posed evidence agrees on it.
  const std::optional<Eigen::Vector3d>& up_world() const { return up_world_; }
  /// The carried up in the camera frame of the last frame, when there is one.
  const std::optional<Eigen::Vector3d>& carried_up_cam() const { return carried_cam_; }
  const GravityConfig& config() const { return config_; }

 private:
  struct Cluster {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();  ///< Sum of weight * unit world normal.
    double weight = 0.0;                            ///< Sum of weights, m^2.
  };
  void Accumulate(const std::vector<WeightedNormal>& normals_cam, const Eigen::Matrix3d& R);
  void EstimateWorld(const Eigen::Matrix3d& R_world_camera);
  bool Propagate(const std::optional<Eigen::Isometry3d>& T_world_camera);
  GravityEstimate TrackCamera(const std::vector<WeightedNormal>& normals_cam, bool moved);
  GravityEstimate Confirm(const std::vector<WeightedNormal>& normals_cam, bool from_scratch);

  GravityConfig config_;
  // Posed evidence (world frame).
  std::vector<Cluster> clusters_;
  Eigen::Vector3d camera_up_sum_world_ = Eigen::Vector3d::Zero();  ///< Sum of R * (-y).
  int posed_frames_ = 0;
  std::optional<Eigen::Vector3d> up_world_;
  // Carried estimate (camera frame of the last frame).
  std::optional<Eigen::Vector3d> carried_cam_;
  int stale_frames_ = 0;  ///< Frames since the carried up was last confirmed or moved by a pose.
  std::optional<Eigen::Vector3d> pending_cam_;  ///< Candidate replacement awaiting confirmation.
  int pending_count_ = 0;
  std::optional<Eigen::Matrix3d> last_R_world_camera_;  ///< Rotation of the previous frame.
};

}  // namespace strux::components

namespace strux {
template <>
struct EnumNames<components::GravitySource> {
  using G = components::GravitySource;
  static constexpr std::array<std::pair<G, const char*>, 5> kTable{{{G::kWorld, "world"},
                                                                    {G::kFloor, "floor"},
                                                                    {G::kWalls, "walls"},
                                                                    {G::kCarried, "carried"},
                                                                    {G::kPrior, "prior"}}};
};
}  // namespace strux
