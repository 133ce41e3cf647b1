#include "strux/components/gravity.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>

#include "strux/components/geometry_labels.hpp"

namespace strux::components {
namespace {

constexpr int kRefineIterations = 5;
constexpr size_t kMaxPairNormals = 8;   // wall-pair candidates from the heaviest normals only
constexpr double kSameUpDeg = 1.0;      // candidates refining to within this are one hypothesis
constexpr double kAgreeMinShare = 0.2;  // floors and walls must agree when each side has this
                                        // share of their weight (a light side cannot veto)

double Rad(double deg) { return deg * M_PI / 180.0; }

Eigen::Vector3d Toward(const Eigen::Vector3d& v, const Eigen::Vector3d& ref) {
  return v.dot(ref) < 0.0 ? Eigen::Vector3d(-v) : v;
}

/// One candidate up and the evidence it explains.
struct Fit {
  Eigen::Vector3d up = -Eigen::Vector3d::UnitY();  ///< Unit.
  double horizontal_w = 0.0;  ///< Weight of the normals within tolerance of +-up, m^2.
  double vertical_w = 0.0;    ///< Weight of the normals within tolerance of perpendicular, m^2.
  double manhattan_w = 0.0;   ///< Part of vertical_w parallel or perpendicular to the heaviest
                              ///< vertical normal (walls of one rectangular room), m^2.
  bool walls_span = false;    ///< Two vertical normals at least wall_pair_min_angle_deg apart.
  bool agree = true;          ///< Horizontal-only and wall-only ups agree within agree_tol_deg
                              ///< (checked when both sides carry kAgreeMinShare of the weight).
  /// The weight the hypothesis explains as the structure of a rectangular room: horizontal
  /// planes and the walls that fit one rectangular frame (a board leaning at 40 deg to the
  /// floor does not make the floor a wall).
  double support() const { return horizontal_w + manhattan_w; }
  /// Clear evidence: a horizontal plane or two non-parallel walls, agreeing with each other.
  bool clear() const { return agree && (horizontal_w > 0.0 || walls_span); }
  GravitySource source() const {
    return horizontal_w > 0.0 ? GravitySource::kFloor : GravitySource::kWalls;
  }
};

/// The eigenvector of the largest eigenvalue of the symmetric `M`, signed toward `ref`. When the
/// largest eigenvalue is (nearly) double, `ref` projected onto its eigenspace instead, so that a
/// degenerate system (one wall direction only) does not jump away from `ref`.
Eigen::Vector3d TopEigenvector(const Eigen::Matrix3d& M, const Eigen::Vector3d& ref) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);  // eigenvalues ascending
  const Eigen::Vector3d& l = es.eigenvalues();
  const Eigen::Matrix3d& V = es.eigenvectors();
  const double scale = std::max({std::abs(l(0)), std::abs(l(2)), 1e-12});
  if (l(2) - l(1) < 1e-6 * scale) {
    const Eigen::Vector3d p = ref - ref.dot(V.col(0)) * V.col(0);
    if (p.norm() > 1e-9) return p.normalized();
  }
  return Toward(V.col(2).normalized(), ref);
}

/// Final membership of `f.up` (see Fit): weights, the wall span and floor/wall agreement.
void Classify(const std::vector<WeightedNormal>& ns, const GravityConfig& c, Fit& f) {
  const double cos_h = std::cos(Rad(c.plane_tol_deg));
  const double sin_v = std::sin(Rad(c.plane_tol_deg));
  const double cos_pair = std::cos(Rad(c.wall_pair_min_angle_deg));
  Eigen::Matrix3d Mh = Eigen::Matrix3d::Zero(), Mv = Eigen::Matrix3d::Zero();
  std::vector<const WeightedNormal*> walls;
  const WeightedNormal* heaviest = nullptr;
  f.horizontal_w = f.vertical_w = f.manhattan_w = 0.0;
  for (const auto& n : ns) {
    const double a = std::abs(n.normal.dot(f.up));
    if (a >= cos_h) {
      f.horizontal_w += n.weight;
      Mh += n.weight * n.normal * n.normal.transpose();
    } else if (a <= sin_v) {
      f.vertical_w += n.weight;
      Mv += n.weight * n.normal * n.normal.transpose();
      walls.push_back(&n);
      if (heaviest == nullptr || n.weight > heaviest->weight) heaviest = &n;
    }
  }
  for (const WeightedNormal* w : walls) {
    const double a = std::abs(w->normal.dot(heaviest->normal));
    if (a >= cos_h || a <= sin_v) f.manhattan_w += w->weight;
  }
  f.walls_span = false;
  for (size_t i = 0; i < walls.size() && !f.walls_span; ++i)
    for (size_t j = i + 1; j < walls.size() && !f.walls_span; ++j)
      f.walls_span = std::abs(walls[i]->normal.dot(walls[j]->normal)) <= cos_pair;
  f.agree = true;
  const double light = std::min(f.horizontal_w, f.vertical_w);
  if (f.walls_span && light > 0.0 && light >= kAgreeMinShare * (f.horizontal_w + f.vertical_w)) {
    const Eigen::Vector3d up_h = TopEigenvector(Mh, f.up);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Mv);
    const Eigen::Vector3d up_v = Toward(es.eigenvectors().col(0).normalized(), f.up);
    f.agree = AngleBetweenDeg(up_h, up_v) <= c.agree_tol_deg;
  }
}

/// Robust refinement from `seed` (see the file comment of gravity.hpp).
Fit Refine(const std::vector<WeightedNormal>& ns, const Eigen::Vector3d& seed,
           const GravityConfig& c) {
  const double cos_h = std::cos(Rad(c.plane_tol_deg));
  const double sin_v = std::sin(Rad(c.plane_tol_deg));
  Fit f;
  f.up = seed.normalized();
  for (int it = 0; it < kRefineIterations; ++it) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    bool any = false;
    for (const auto& n : ns) {
      const double a = std::abs(n.normal.dot(f.up));
      if (a >= cos_h || a <= sin_v) {
        M += (a >= cos_h ? n.weight : -n.weight) * n.normal * n.normal.transpose();
        any = true;
      }
    }
    if (!any) break;
    const Eigen::Vector3d u = TopEigenvector(M, f.up);
    const bool converged = u.dot(f.up) > 1.0 - 1e-12;
    f.up = u;
    if (converged) break;
  }
  Classify(ns, c, f);
  return f;
}

/// Candidate ups: every normal and the cross product of every non-parallel pair of the heaviest
/// normals, signed toward `toward`.
std::vector<Eigen::Vector3d> Candidates(const std::vector<WeightedNormal>& ns,
                                        const Eigen::Vector3d& toward, const GravityConfig& c) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& n : ns) out.push_back(Toward(n.normal, toward));
  std::vector<size_t> idx(ns.size());
  std::iota(idx.begin(), idx.end(), size_t{0});
  const size_t k = std::min(idx.size(), kMaxPairNormals);
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(),
                    [&](size_t a, size_t b) { return ns[a].weight > ns[b].weight; });
  const double cos_pair = std::cos(Rad(c.wall_pair_min_angle_deg));
  for (size_t i = 0; i < k; ++i) {
    for (size_t j = i + 1; j < k; ++j) {
      const Eigen::Vector3d& a = ns[idx[i]].normal;
      const Eigen::Vector3d& b = ns[idx[j]].normal;
      if (std::abs(a.dot(b)) <= cos_pair) out.push_back(Toward(a.cross(b).normalized(), toward));
    }
  }
  return out;
}

/// The distinct clear hypotheses of `ns`, ups signed toward `toward`.
std::vector<Fit> Hypotheses(const std::vector<WeightedNormal>& ns, const Eigen::Vector3d& toward,
                            const GravityConfig& c) {
  std::vector<Fit> fits;
  for (const Eigen::Vector3d& cand : Candidates(ns, toward, c)) {
    Fit f = Refine(ns, cand, c);
    f.up = Toward(f.up, toward);
    if (!f.clear()) continue;
    bool merged = false;
    for (Fit& g : fits) {
      if (AngleBetweenDeg(g.up, f.up) < kSameUpDeg) {
        if (f.support() > g.support()) g = f;
        merged = true;
        break;
      }
    }
    if (!merged) fits.push_back(f);
  }
  return fits;
}

/// The hypothesis with the most support within `gate_deg` of `ref` (ties: the nearer).
std::optional<Fit> BestNear(const std::vector<Fit>& fits, const Eigen::Vector3d& ref,
                            double gate_deg) {
  std::optional<Fit> best;
  for (const Fit& f : fits) {
    const double a = AngleBetweenDeg(f.up, ref);
    if (a > gate_deg) continue;
    if (!best || f.support() > best->support() ||
        (f.support() == best->support() && a < AngleBetweenDeg(best->up, ref)))
      best = f;
  }
  return best;
}

/// Among the plausible hypotheses (support >= plausible_ratio of the best), the one nearest
/// `prior`, when it is within `max_tilt_deg` of it and nearer by init_margin_deg than every
/// other plausible axis; std::nullopt when the view is ambiguous.
std::optional<Fit> Unambiguous(const std::vector<Fit>& fits, const Eigen::Vector3d& prior,
                               double max_tilt_deg, const GravityConfig& c) {
  double top = 0.0;
  for (const Fit& f : fits) top = std::max(top, f.support());
  if (!(top > 0.0)) return std::nullopt;
  const double plausible = c.plausible_ratio * top;
  const Fit* best = nullptr;
  for (const Fit& f : fits) {
    if (f.support() >= plausible &&
        (!best || AngleBetweenDeg(f.up, prior) < AngleBetweenDeg(best->up, prior)))
      best = &f;
  }
  const double a_best = AngleBetweenDeg(best->up, prior);
  if (a_best > max_tilt_deg) return std::nullopt;
  for (const Fit& f : fits) {
    if (f.support() < plausible || AngleBetweenDeg(f.up, best->up) <= 2.0 * c.plane_tol_deg)
      continue;
    if (AngleBetweenDeg(f.up, prior) < a_best + c.init_margin_deg) return std::nullopt;
  }
  return *best;
}

/// True when more of the frame's weight is oblique to `up` (neither within `gate_deg` of
/// parallel nor of perpendicular) than consistent with it: the camera has turned further than
/// the carried up allows.
bool Contradicts(const std::vector<WeightedNormal>& ns, const Eigen::Vector3d& up,
                 double gate_deg) {
  const double cos_g = std::cos(Rad(gate_deg)), sin_g = std::sin(Rad(gate_deg));
  double consistent = 0.0, oblique = 0.0;
  for (const auto& n : ns) {
    const double a = std::abs(n.normal.dot(up));
    (a >= cos_g || a <= sin_g ? consistent : oblique) += n.weight;
  }
  return oblique > consistent;
}

/// The large planes of a frame as weighted unit normals (camera frame).
std::vector<WeightedNormal> LargePlanes(const std::vector<DetectedPlane>& planes,
                                        const GravityConfig& c) {
  std::vector<WeightedNormal> out;
  for (const auto& p : planes) {
    const double area = p.extent_m.x() * p.extent_m.y();
    const double len = p.plane_cam.normal.norm();
    if (!(area >= c.min_plane_area_m2) || !(area > 0.0) || !(len > 1e-9) ||
        !p.plane_cam.normal.allFinite())
      continue;
    out.push_back({p.plane_cam.normal / len, std::min(area, c.max_plane_weight_m2)});
  }
  return out;
}

}  // namespace

GravityTracker::GravityTracker(const GravityConfig& config) : config_(config) {
  config_.Validate();
}

void GravityTracker::Reset() {
  clusters_.clear();
  camera_up_sum_world_.setZero();
  posed_frames_ = 0;
  up_world_.reset();
  carried_cam_.reset();
  stale_frames_ = 0;
  pending_cam_.reset();
  pending_count_ = 0;
  last_R_world_camera_.reset();
}

GravityEstimate GravityTracker::Update(const std::vector<DetectedPlane>& planes,
                                       const std::optional<Eigen::Isometry3d>& T_world_camera) {
  const std::vector<WeightedNormal> ns = LargePlanes(planes, config_);
  const bool moved = Propagate(T_world_camera);
  if (T_world_camera) {
    const Eigen::Matrix3d R = T_world_camera->linear();
    Accumulate(ns, R);
    EstimateWorld(R);
    if (up_world_) {
      const Eigen::Vector3d up_cam = (R.transpose() * *up_world_).normalized();
      carried_cam_ = up_cam;  // carried on if later frames have no pose
      stale_frames_ = 0;
      pending_cam_.reset();
      pending_count_ = 0;
      return {up_cam, GravitySource::kWorld};
    }
  }
  return TrackCamera(ns, moved);
}

bool GravityTracker::Propagate(const std::optional<Eigen::Isometry3d>& T_world_camera) {
  bool moved = false;
  if (T_world_camera && last_R_world_camera_) {
    // The carried up moves with the camera: up_cur = R_cur^T R_prev up_prev.
    const Eigen::Matrix3d R_cur_prev = T_world_camera->linear().transpose() * *last_R_world_camera_;
    if (carried_cam_) {
      carried_cam_ = (R_cur_prev * *carried_cam_).normalized();
      moved = true;
    }
    if (pending_cam_) pending_cam_ = (R_cur_prev * *pending_cam_).normalized();
  }
  last_R_world_camera_.reset();
  if (T_world_camera) last_R_world_camera_ = Eigen::Matrix3d(T_world_camera->linear());
  return moved;
}

void GravityTracker::Accumulate(const std::vector<WeightedNormal>& normals_cam,
                                const Eigen::Matrix3d& R) {
  ++posed_frames_;
  camera_up_sum_world_ += R * -Eigen::Vector3d::UnitY();
  const double cos_c = std::cos(Rad(config_.cluster_angle_deg));
  for (const auto& n : normals_cam) {
    const Eigen::Vector3d nw = (R * n.normal).normalized();
    Cluster* into = nullptr;
    double best = cos_c;
    for (Cluster& c : clusters_) {
      const double d = nw.dot(c.sum.normalized());
      if (d >= best) {
        best = d;
        into = &c;
      }
    }
    if (into == nullptr) {
      clusters_.push_back({n.weight * nw, n.weight});
    } else {
      into->sum += n.weight * nw;
      into->weight += n.weight;
    }
  }
  while (clusters_.size() > static_cast<size_t>(config_.max_clusters)) {
    clusters_.erase(
        std::min_element(clusters_.begin(), clusters_.end(),
                         [](const Cluster& a, const Cluster& b) { return a.weight < b.weight; }));
  }
}

void GravityTracker::EstimateWorld(const Eigen::Matrix3d& R_world_camera) {
  if (posed_frames_ < config_.min_posed_frames) return;
  // The first axis is picked near the carried up when there is one (found in views where it was
  // unambiguous and moved exactly by the poses since), else (and when the established axis stops
  // being plausible) near the mean camera up, which must point clearly one way.
  Eigen::Vector3d prior = -Eigen::Vector3d::UnitZ();
  double prior_max_deg = config_.prior_max_deg;
  if (carried_cam_ && !up_world_) {
    prior = (R_world_camera * *carried_cam_).normalized();
    prior_max_deg = config_.max_gate_deg;
  } else {
    const double prior_len = camera_up_sum_world_.norm();
    if (!(prior_len >= 0.3 * posed_frames_)) return;
    prior = camera_up_sum_world_ / prior_len;
  }
  std::vector<WeightedNormal> ns;
  for (const Cluster& c : clusters_) ns.push_back({c.sum.normalized(), c.weight});
  const std::vector<Fit> fits = Hypotheses(ns, prior, config_);
  if (up_world_) {
    // Established: refine; switch axis only when the current one stops being plausible.
    const Fit cur = Refine(ns, *up_world_, config_);
    double top = cur.support();
    for (const Fit& f : fits) top = std::max(top, f.support());
    if (cur.clear() && cur.support() >= config_.plausible_ratio * top) {
      up_world_ = cur.up;
      return;
    }
  }
  const auto f = Unambiguous(fits, prior, prior_max_deg, config_);
  if (f && f->support() >= config_.min_support_m2) up_world_ = f->up;
}

GravityEstimate GravityTracker::TrackCamera(const std::vector<WeightedNormal>& normals_cam,
                                            bool moved) {
  if (moved) stale_frames_ = 0;  // moved exactly by the relative rotation: not stale
  if (carried_cam_ && stale_frames_ > config_.max_carry_frames) carried_cam_.reset();
  if (!carried_cam_) return Confirm(normals_cam, /*from_scratch=*/true);
  const double gate = std::min(config_.max_step_deg + config_.step_growth_deg * stale_frames_,
                               config_.max_gate_deg);
  const auto best = BestNear(Hypotheses(normals_cam, *carried_cam_, config_), *carried_cam_, gate);
  if (best) {
    carried_cam_ = best->up;
    stale_frames_ = 0;
    pending_cam_.reset();
    pending_count_ = 0;
    return {best->up, best->source()};
  }
  if (!moved) ++stale_frames_;  // one more frame in which the camera turned unseen
  if (Contradicts(normals_cam, *carried_cam_, gate)) return Confirm(normals_cam, false);
  pending_cam_.reset();
  pending_count_ = 0;
  return {*carried_cam_, GravitySource::kCarried};
}

GravityEstimate GravityTracker::Confirm(const std::vector<WeightedNormal>& normals_cam,
                                        bool from_scratch) {
  const Eigen::Vector3d prior = -Eigen::Vector3d::UnitY();
  std::optional<Fit> f;
  // Starting: the pending up is followed like a carried one (the same hypothesis within
  // max_step_deg; poses move it exactly), so the camera may tilt beyond init_max_tilt_deg while
  // it is confirmed.
  if (from_scratch && pending_cam_) {
    f = BestNear(Hypotheses(normals_cam, *pending_cam_, config_), *pending_cam_,
                 config_.max_step_deg);
  }
  if (!f) {
    f = Unambiguous(Hypotheses(normals_cam, prior, config_), prior, config_.init_max_tilt_deg,
                    config_);
  }
  const GravityEstimate keep = from_scratch
                                   ? GravityEstimate{prior, GravitySource::kPrior}
                                   : GravityEstimate{*carried_cam_, GravitySource::kCarried};
  if (!f) {
    pending_cam_.reset();
    pending_count_ = 0;
    return keep;
  }
  const bool repeats =
      pending_cam_ && AngleBetweenDeg(*pending_cam_, f->up) <= config_.max_step_deg;
  pending_count_ = repeats ? pending_count_ + 1 : 1;
  pending_cam_ = f->up;
  if (pending_count_ >= config_.confirm_frames) {
    carried_cam_ = f->up;
    stale_frames_ = 0;
    pending_cam_.reset();
    pending_count_ = 0;
    return {f->up, f->source()};
  }
  // Not confirmed yet: from scratch, this frame's own unambiguous estimate is the best there is.
  return from_scratch ? GravityEstimate{f->up, f->source()} : keep;
}

}  // namespace strux::components
