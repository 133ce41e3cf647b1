#pragma once
/// \file floor_reference.hpp
/// The reference floor of a posed RGB-D sequence without ground-truth geometry (7-Scenes, TUM
/// with groundtruth.txt, ScanNet): one world-frame plane fitted once to the depth of all posed
/// frames, and the per-frame tests against it (is it visible, which detected plane matches it).
/// Used by `strux eval floor` (eval/floor_eval.hpp), the redkitchen tests and strux-bench
/// (tests/common/redkitchen.hpp), so all of them score floors the same way.
///
/// Header-only on purpose and Eigen + strux/geometry only: the tests of the detector and the
/// bench include it without linking the evaluation library (which pulls in io and pipeline).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/random.hpp"

namespace strux::eval {

/// Fraction of an image's pixels on the floor for a frame to see it: the redkitchen benchmark's
/// 3000 pixels of 640x480.
constexpr double kMinFloorFraction = 3000.0 / (640.0 * 480.0);

namespace floor_detail {

/// RANSAC over `pts` (scoring every `score_stride`-th point) for the plane with the most inliers
/// within `threshold_m` whose normal lies within `cone_deg` of `axis`; normal returned toward
/// `axis`. Returns the inlier count of the scored subset (0 when nothing qualified). Draws from
/// strux::Rng with a fixed seed: the same points give the same plane.
inline size_t RansacPlaneInCone(const std::vector<Eigen::Vector3d>& pts,
                                const Eigen::Vector3d& axis, double cone_deg, double threshold_m,
                                int iterations, size_t score_stride, Plane* best) {
  Rng rng(12345);
  const uint32_t n = static_cast<uint32_t>(pts.size());
  size_t best_count = 0;
  const double cos_cone = std::cos(cone_deg * M_PI / 180.0);
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d& a = pts[rng.Below(n)];
    const Eigen::Vector3d& b = pts[rng.Below(n)];
    const Eigen::Vector3d& c = pts[rng.Below(n)];
    Eigen::Vector3d nrm = (b - a).cross(c - a);
    if (nrm.norm() < 1e-9) continue;
    nrm.normalize();
    if (nrm.dot(axis) < 0) nrm = -nrm;
    if (nrm.dot(axis) < cos_cone) continue;
    const Plane p = Plane::FromPointNormal(a, nrm);
    size_t count = 0;
    for (size_t i = 0; i < pts.size(); i += score_stride) {
      count += std::abs(p.SignedDistance(pts[i])) < threshold_m;
    }
    if (count > best_count) {
      best_count = count;
      *best = p;
    }
  }
  return best_count;
}

/// Least-squares refinement of `plane` on the points of `pts` within each band in turn (metres);
/// the normal keeps its side relative to `axis`.
inline Plane RefinePlane(const std::vector<Eigen::Vector3d>& pts, Plane plane,
                         const Eigen::Vector3d& axis, std::initializer_list<double> bands) {
  for (double band : bands) {
    PlaneStats stats;
    for (const auto& p : pts) {
      if (std::abs(plane.SignedDistance(p)) < band) stats.Add(p);
    }
    const auto fit = stats.Fit();
    if (!fit) break;
    Eigen::Vector3d n = fit->plane.normal;
    if (n.dot(axis) < 0) n = -n;
    plane = Plane::FromPointNormal(fit->centroid, n);
  }
  return plane;
}

/// Height (along `up`) of the local maximum of the lowest dense layer of `heights`: 1 cm bins,
/// smoothed over 3 bins, the first bin from below with at least 15 % of the peak, climbed to its
/// local maximum. Throws std::runtime_error when there is none.
inline double LowestDenseLayer(const std::vector<double>& heights) {
  const auto [lo, hi] = std::minmax_element(heights.begin(), heights.end());
  const double hmin = *lo, bin = 0.01;
  const int nbins = static_cast<int>((*hi - hmin) / bin) + 1;
  std::vector<double> hist(nbins, 0.0);
  for (double hh : heights) hist[static_cast<int>((hh - hmin) / bin)] += 1.0;
  std::vector<double> smooth(nbins, 0.0);
  for (int b = 0; b < nbins; ++b) {
    for (int k = -1; k <= 1; ++k) {
      if (b + k >= 0 && b + k < nbins) smooth[b] += hist[b + k];
    }
  }
  const double peak = *std::max_element(smooth.begin(), smooth.end());
  for (int b = 0; b < nbins; ++b) {
    if (smooth[b] >= 0.15 * peak) {
      int top = b;
      while (top + 1 < nbins && smooth[top + 1] >= smooth[top]) ++top;
      return hmin + (top + 0.5) * bin;
    }
  }
  throw std::runtime_error("reference floor: no floor layer");
}

/// Frame-balanced least-squares fits of the points within 5 cm of `floor` (three passes): every
/// frame that sees the floor gets the same total weight, since the per-frame floors disagree by a
/// few cm and 1-2 deg (pose and depth-calibration errors), and the band holds every frame's
/// floor. A frame with fewer points in the band than `min_points[f]` (kMinFloorFraction of its
/// samples) or than half the median of the frames that reach it (it sees little floor: a wall's
/// bottom edge, a sliver past a cupboard) weighs as if it had that many, so that a handful of
/// points cannot tilt the plane.
inline Plane FrameBalancedRefit(const std::vector<Eigen::Vector3d>& pts,
                                const std::vector<int>& frame_of,
                                const std::vector<double>& min_points, Plane floor,
                                const Eigen::Vector3d& up) {
  const double band = 0.05;
  for (int it = 0; it < 3; ++it) {
    std::vector<double> per_frame(min_points.size(), 0.0);
    for (size_t i = 0; i < pts.size(); ++i) {
      if (std::abs(floor.SignedDistance(pts[i])) < band) per_frame[frame_of[i]] += 1.0;
    }
    std::vector<double> seen;
    for (size_t f = 0; f < per_frame.size(); ++f) {
      if (per_frame[f] >= min_points[f]) seen.push_back(per_frame[f]);
    }
    std::sort(seen.begin(), seen.end());
    const double half_median = seen.empty() ? 1.0 : 0.5 * seen[seen.size() / 2];
    PlaneStats stats;
    for (size_t i = 0; i < pts.size(); ++i) {
      const int f = frame_of[i];
      if (std::abs(floor.SignedDistance(pts[i])) < band)
        stats.Add(pts[i], 1.0 / std::max({per_frame[f], min_points[f], half_median}));
    }
    const auto fit = stats.Fit();
    if (!fit) break;
    Eigen::Vector3d n = fit->plane.normal;
    if (n.dot(up) < 0) n = -n;
    floor = Plane::FromPointNormal(fit->centroid, n);
  }
  return floor;
}

}  // namespace floor_detail

namespace floor_detail {

/// World points of every 4th pixel of every 4th row (depth in (0.2, 6] m) of the posed frames,
/// with the frame of each point, the per-frame minimum floor samples (kMinFloorFraction of the
/// frame's samples) and the mean camera -y axis (a coarse up).
struct WorldSamples {
  std::vector<Eigen::Vector3d> pts;
  std::vector<int> frame_of;
  std::vector<double> min_points;
  Eigen::Vector3d coarse_up = Eigen::Vector3d::Zero();
};

inline WorldSamples CollectWorldSamples(const std::vector<RgbdFrame>& frames) {
  WorldSamples s;
  s.min_points.assign(frames.size(), 1.0);
  for (size_t fi = 0; fi < frames.size(); ++fi) {
    const RgbdFrame& f = frames[fi];
    if (!f.T_world_camera) continue;
    const Eigen::Isometry3d& T = *f.T_world_camera;
    s.coarse_up -= T.linear().col(1);
    const int w = f.depth.width(), h = f.depth.height();
    s.min_points[fi] = std::max(1.0, kMinFloorFraction * ((w + 3) / 4) * ((h + 3) / 4));
    for (int v = 0; v < h; v += 4) {
      for (int u = 0; u < w; u += 4) {
        const float z = f.depth.MetresAt(static_cast<size_t>(v) * w + u);
        if (z <= 0.2f || z > 6.0f) continue;
        s.pts.push_back(T * f.camera.Backproject(u, v, z));
        s.frame_of.push_back(static_cast<int>(fi));
      }
    }
  }
  if (s.pts.size() < 1000 || s.coarse_up.norm() < 1e-9)
    throw std::runtime_error("reference floor: too few posed depth points");
  s.coarse_up.normalize();
  return s;
}

}  // namespace floor_detail

/// The reference floor plane in the world frame of the poses, fitted to the depth of all
/// `frames` that have a pose (others are ignored). Every 4th pixel of every 4th row with depth in
/// (0.2, 6] m is back-projected to the world.
/// (1) The true "up": the camera is held upright but pitched (about 21 deg down in redkitchen),
/// so the mean camera -y axis is only a coarse guess; the dominant plane within 40 deg of it is
/// horizontal (floor, table or counter) and its least-squares normal gives the up direction.
/// (2) The lowest dense layer of the height histogram along that up (the floor: the lowest
/// dominant horizontal plane) seeds a RANSAC restricted to planes within 5 deg of up, refined by
/// least squares with shrinking bands (3, 2, 1.5 cm), then by frame-balanced fits (5 cm band;
/// frames that see little floor weigh less, see FrameBalancedRefit).
/// Accuracy: on the 50 redkitchen frames it agrees with the fit the benchmark used before it moved
/// here (0.001 deg, 0.03 mm). On exact synthetic depth of a small furnished room it is about
/// 0.8 deg / 1 cm off the true floor: wall and furniture points within the 5 cm band of the final
/// fit pull it (strux synth sequences are therefore scored against their ground truth). A
/// narrower or flatness-filtered final fit removes that on synthetic data but moves the redkitchen
/// reference by 0.6-0.9 deg and 2-4 cm away from the floors of the individual frames (range-
/// dependent depth distortion: the near floor and the far floor disagree), so it is not used.
/// The returned normal points up (toward the free space above the floor). Throws
/// std::runtime_error when there are too few posed points or no floor layer.
inline Plane FitReferenceFloorWorld(const std::vector<RgbdFrame>& frames) {
  using floor_detail::RansacPlaneInCone;
  using floor_detail::RefinePlane;
  const floor_detail::WorldSamples s = floor_detail::CollectWorldSamples(frames);
  const std::vector<Eigen::Vector3d>& pts = s.pts;

  // (1) Up direction from the dominant near-horizontal plane.
  Plane horizontal;
  if (RansacPlaneInCone(pts, s.coarse_up, 40.0, 0.015, 1500, 31, &horizontal) == 0)
    throw std::runtime_error("reference floor: no horizontal plane");
  horizontal = RefinePlane(pts, horizontal, s.coarse_up, {0.03, 0.02, 0.015});
  const Eigen::Vector3d up = horizontal.normal;

  // (2) The lowest dense layer along up seeds the floor.
  std::vector<double> heights(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) heights[i] = up.dot(pts[i]);
  const double seed_h = floor_detail::LowestDenseLayer(heights);
  std::vector<Eigen::Vector3d> cand;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (std::abs(heights[i] - seed_h) < 0.08) cand.push_back(pts[i]);
  }
  if (cand.size() < 100) throw std::runtime_error("reference floor: sparse floor layer");
  Plane floor;
  if (RansacPlaneInCone(cand, up, 5.0, 0.015, 1000, 3, &floor) == 0)
    throw std::runtime_error("reference floor: no floor plane");
  floor = RefinePlane(pts, floor, up, {0.03, 0.02, 0.015, 0.015});
  return floor_detail::FrameBalancedRefit(pts, s.frame_of, s.min_points, floor, up);
}

/// The reference floor of `frames` refitted from `seed_world` (the floor of a longer stretch of
/// the same sequence, e.g. FitReferenceFloorWorld of all its frames): least squares in bands of
/// 8, 5, 3, 2 and 1.5 cm around it, then the frame-balanced fits of FitReferenceFloorWorld. For
/// a part of a sequence whose own lowest dense layer is not the floor (the camera looks at a
/// table, the floor is a sliver). Throws std::runtime_error when all frames together have fewer
/// samples within 5 cm of the seed than one frame needs to see the floor (kMinFloorFraction of
/// its samples), or when the refit moves more than 5 deg or 10 cm (offset at the world origin)
/// from the seed (that is not the seed's floor).
inline Plane RefitReferenceFloorWorld(const std::vector<RgbdFrame>& frames,
                                      const Plane& seed_world) {
  const floor_detail::WorldSamples s = floor_detail::CollectWorldSamples(frames);
  size_t near = 0;
  for (const auto& p : s.pts) near += std::abs(seed_world.SignedDistance(p)) < 0.05;
  const double need = *std::max_element(s.min_points.begin(), s.min_points.end());
  if (static_cast<double>(near) < need)
    throw std::runtime_error("reference floor: the frames do not see the seed floor");
  const Eigen::Vector3d up = seed_world.normal;
  Plane floor = floor_detail::RefinePlane(s.pts, seed_world, up, {0.08, 0.05, 0.03, 0.02, 0.015});
  floor = floor_detail::FrameBalancedRefit(s.pts, s.frame_of, s.min_points, floor, up);
  const double moved = std::abs(floor.d - seed_world.d);  // both normals point up
  if (floor.AngleDeg(seed_world) > 5.0 || moved > 0.10)
    throw std::runtime_error("reference floor: the refit left the seed floor");
  return floor;
}

/// Valid depth pixels of `depth` (camera `camera`) whose back-projected point lies within
/// `band_m` metres of the camera-frame plane `floor_cam`.
inline size_t PixelsNearPlane(const DepthImage& depth, const PinholeCamera& camera,
                              const Plane& floor_cam, double band_m) {
  size_t n = 0;
  const int w = depth.width(), h = depth.height();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = depth.MetresAt(static_cast<size_t>(v) * w + u);
      if (z > 0.0f && std::abs(floor_cam.SignedDistance(camera.Backproject(u, v, z))) < band_m) ++n;
    }
  }
  return n;
}

/// The plane that all of one frame's floor pixels give: the reference floor `floor_cam` of a
/// sequence (camera frame, normal toward the camera) refitted to the frame's own depth. Pose
/// errors of a few cm and 1-2 deg move a sequence-wide reference off the floor that the frame
/// sees; this removes them, so that a detector is scored on what the frame's depth shows.
/// Samples every 2nd pixel of every 2nd row within `band_m` of `floor_cam`; RANSAC for the plane
/// within 5 deg of it with the most samples within 1.5 cm; least squares in bands of 3, 2 and
/// 1.5 cm. Returns std::nullopt when fewer than `min_samples` samples are in the band or the refit
/// moved more than 5 deg or `band_m` from `floor_cam` (then the sequence reference stands).
inline std::optional<Plane> RefitFloorToFrame(const DepthImage& depth, const PinholeCamera& camera,
                                              const Plane& floor_cam, double band_m,
                                              size_t min_samples) {
  std::vector<Eigen::Vector3d> pts;
  const int w = depth.width(), h = depth.height();
  for (int v = 0; v < h; v += 2) {
    for (int u = 0; u < w; u += 2) {
      const float z = depth.MetresAt(static_cast<size_t>(v) * w + u);
      if (z <= 0.0f) continue;
      const Eigen::Vector3d p = camera.Backproject(u, v, z);
      if (std::abs(floor_cam.SignedDistance(p)) < band_m) pts.push_back(p);
    }
  }
  if (pts.size() < std::max<size_t>(min_samples, 3)) return std::nullopt;
  const Eigen::Vector3d axis = floor_cam.normal;
  Plane fit = floor_cam;
  if (floor_detail::RansacPlaneInCone(pts, axis, 5.0, 0.015, 300, 3, &fit) == 0)
    return std::nullopt;
  fit = floor_detail::RefinePlane(pts, fit, axis, {0.03, 0.02, 0.015});
  const Plane a = fit.OrientedToward(Eigen::Vector3d::Zero());
  const Plane b = floor_cam.OrientedToward(Eigen::Vector3d::Zero());
  if (a.AngleDeg(b) > 5.0 || std::abs(a.d - b.d) > band_m) return std::nullopt;
  return a;
}

/// The plane of a set that best matches a reference plane (both camera frame).
struct PlaneMatch {
  int index = -1;          ///< Index of the best plane, -1 for an empty set.
  double angle_deg = 0.0;  ///< Angle between the normals, degrees.
  double offset_m = 0.0;   ///< d_plane - d_reference (canonical, d >= 0), metres; > 0 = farther.
  bool within = false;     ///< Within both tolerances.
};

/// The plane of `planes_cam` closest to `reference_cam` (canonical forms, normals toward the
/// camera): the smallest max(angle / angle_tol_deg, |offset| / offset_tol_m), so a plane within
/// both tolerances, when there is one, is the one returned.
inline PlaneMatch BestPlaneMatch(const std::vector<Plane>& planes_cam, const Plane& reference_cam,
                                 double angle_tol_deg, double offset_tol_m) {
  const Plane ref = reference_cam.OrientedToward(Eigen::Vector3d::Zero());
  PlaneMatch best;
  double best_score = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < planes_cam.size(); ++i) {
    const Plane q = planes_cam[i].OrientedToward(Eigen::Vector3d::Zero());
    const double angle = q.AngleDeg(ref), offset = q.d - ref.d;
    const double score = std::max(angle / angle_tol_deg, std::abs(offset) / offset_tol_m);
    if (score < best_score) {
      best_score = score;
      best = {static_cast<int>(i), angle, offset, score <= 1.0};
    }
  }
  return best;
}

}  // namespace strux::eval
