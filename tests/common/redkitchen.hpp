#pragma once
/// \file redkitchen.hpp
/// Test and benchmark support for the real 7-Scenes "redkitchen" frames 150-199 in
/// STRUX_SHARED_DATA_DIR/redkitchen-150-199: loading them as RgbdFrames, computing the reference
/// floor plane in the world frame from all frames, and checking a frame's detected planes
/// against it. Header-only; uses OpenCV imgcodecs (tests and benchmarks only, never the core).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::testing {

namespace redkitchen_detail {

/// Reads `count` whitespace-separated numbers from `path`; throws std::runtime_error otherwise.
inline std::vector<double> ReadNumbers(const std::string& path, size_t count) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<double> values;
  double x = 0.0;
  while (values.size() < count && in >> x) values.push_back(x);
  if (values.size() != count) {
    throw std::runtime_error(path + ": expected " + std::to_string(count) + " numbers");
  }
  return values;
}

}  // namespace redkitchen_detail

/// Loads every frame-NNNNNN.{depth,color,pose} triple of a 7-Scenes folder `dir` (sorted by
/// name) with depth scale 1000 and the K of camera-intrinsics.txt (fx = fy = 585, cx = 320,
/// cy = 240 for redkitchen). Returns std::nullopt when `dir` or its frames are absent (so tests
/// can GTEST_SKIP); throws std::runtime_error naming the file for a present but corrupt file.
/// `load_color` false skips decoding the colour images (depth-only users).
inline std::optional<std::vector<RgbdFrame>> LoadRedkitchen(const std::string& dir,
                                                            bool load_color = true) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  std::vector<std::string> stems;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".depth.png";
    if (name.size() > suffix.size() && name.rfind("frame-", 0) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      stems.push_back(name.substr(0, name.size() - suffix.size()));
    }
  }
  if (stems.empty()) return std::nullopt;
  std::sort(stems.begin(), stems.end());

  PinholeCamera camera;
  camera.fx = 585.0;
  camera.fy = 585.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  const std::string k_path = dir + "/camera-intrinsics.txt";
  if (fs::exists(k_path)) {
    const auto k = redkitchen_detail::ReadNumbers(k_path, 9);
    camera.fx = k[0];
    camera.cx = k[2];
    camera.fy = k[4];
    camera.cy = k[5];
  }

  std::vector<RgbdFrame> frames;
  frames.reserve(stems.size());
  for (size_t i = 0; i < stems.size(); ++i) {
    const std::string base = dir + "/" + stems[i];
    RgbdFrame f;
    f.index = i;
    f.timestamp = static_cast<double>(i) / 30.0;
    f.depth_name = stems[i] + ".depth.png";
    const cv::Mat depth = cv::imread(base + ".depth.png", cv::IMREAD_UNCHANGED);
    if (depth.empty() || depth.type() != CV_16UC1) {
      throw std::runtime_error(base + ".depth.png: not a 16-bit single-channel PNG");
    }
    f.depth.depth_scale = 1000.0;
    f.depth.raw = Image<uint16_t>(depth.cols, depth.rows);
    for (int v = 0; v < depth.rows; ++v) {
      const uint16_t* row = depth.ptr<uint16_t>(v);
      std::copy(row, row + depth.cols,
                f.depth.raw.data.begin() + static_cast<size_t>(v) * depth.cols);
    }
    f.camera = camera;
    f.camera.width = depth.cols;
    f.camera.height = depth.rows;
    if (load_color) {
      const cv::Mat bgr = cv::imread(base + ".color.png", cv::IMREAD_COLOR);
      if (!bgr.empty()) {
        f.color_name = stems[i] + ".color.png";
        f.color = ColorImage(bgr.cols, bgr.rows, 3);
        for (int v = 0; v < bgr.rows; ++v) {
          const uint8_t* row = bgr.ptr<uint8_t>(v);
          for (int u = 0; u < bgr.cols; ++u) {
            for (int c = 0; c < 3; ++c) f.color.at(u, v, c) = row[3 * u + 2 - c];
          }
        }
      }
    }
    const std::string pose_path = base + ".pose.txt";
    if (fs::exists(pose_path)) {
      const auto m = redkitchen_detail::ReadNumbers(pose_path, 16);
      Eigen::Matrix4d T;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) T(r, c) = m[4 * r + c];
      }
      if (!T.allFinite()) throw std::runtime_error(pose_path + ": non-finite pose");
      Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
      iso.linear() = T.topLeftCorner<3, 3>();
      iso.translation() = T.topRightCorner<3, 1>();
      f.T_world_camera = iso;
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

namespace redkitchen_detail {

/// RANSAC over `pts` (scoring every `score_stride`-th point) for the plane with the most inliers
/// within `threshold_m` whose normal lies within `cone_deg` of `axis`; normal returned toward
/// `axis`. Returns the inlier count of the scored subset (0 when nothing qualified).
inline size_t RansacPlaneInCone(const std::vector<Eigen::Vector3d>& pts,
                                const Eigen::Vector3d& axis, double cone_deg, double threshold_m,
                                int iterations, size_t score_stride, Plane* best) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  size_t best_count = 0;
  const double cos_cone = std::cos(cone_deg * M_PI / 180.0);
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d& a = pts[pick(rng)];
    const Eigen::Vector3d& b = pts[pick(rng)];
    const Eigen::Vector3d& c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.dot(axis) < 0) n = -n;
    if (n.dot(axis) < cos_cone) continue;
    const Plane p = Plane::FromPointNormal(a, n);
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

}  // namespace redkitchen_detail

/// The reference floor plane in the world frame of the poses, fitted to the data of all
/// `frames` (those with a pose). Every 4th pixel of every 4th row is back-projected to the world.
/// (1) The true "up": the camera is held upright but pitched (about 21 deg down in redkitchen),
/// so the mean camera -y axis is only a coarse guess; the dominant plane within 40 deg of it is
/// horizontal (floor, table or counter) and its least-squares normal gives the up direction.
/// (2) The lowest dense layer of the height histogram along that up seeds a RANSAC restricted to
/// planes within 5 deg of up, refined by least squares with shrinking bands (3, 2, 1.5 cm).
/// The returned normal points up (toward the free space above the floor). Throws
/// std::runtime_error when no floor layer exists.
inline Plane ReferenceFloorWorld(const std::vector<RgbdFrame>& frames) {
  using redkitchen_detail::RansacPlaneInCone;
  using redkitchen_detail::RefinePlane;
  std::vector<Eigen::Vector3d> pts;
  std::vector<int> frame_of;  // frame of each point, for the frame-balanced final fit
  Eigen::Vector3d coarse_up = Eigen::Vector3d::Zero();
  for (const auto& f : frames) {
    if (!f.T_world_camera) continue;
    const Eigen::Isometry3d& T = *f.T_world_camera;
    coarse_up -= T.linear().col(1);
    const int w = f.depth.width(), h = f.depth.height();
    for (int v = 0; v < h; v += 4) {
      for (int u = 0; u < w; u += 4) {
        const float z = f.depth.MetresAt(static_cast<size_t>(v) * w + u);
        if (z <= 0.2f || z > 6.0f) continue;
        pts.push_back(T * f.camera.Backproject(u, v, z));
        frame_of.push_back(static_cast<int>(&f - frames.data()));
      }
    }
  }
  if (pts.size() < 1000 || coarse_up.norm() < 1e-9) {
    throw std::runtime_error("ReferenceFloorWorld: too few posed points");
  }
  coarse_up.normalize();

  // (1) Up direction from the dominant near-horizontal plane.
  Plane horizontal;
  if (RansacPlaneInCone(pts, coarse_up, 40.0, 0.015, 1500, 31, &horizontal) == 0) {
    throw std::runtime_error("ReferenceFloorWorld: no horizontal plane");
  }
  horizontal = RefinePlane(pts, horizontal, coarse_up, {0.03, 0.02, 0.015});
  const Eigen::Vector3d up = horizontal.normal;

  // (2) Height histogram along up, 1 cm bins, smoothed over 3 bins.
  std::vector<double> heights(pts.size());
  double hmin = 1e9, hmax = -1e9;
  for (size_t i = 0; i < pts.size(); ++i) {
    heights[i] = up.dot(pts[i]);
    hmin = std::min(hmin, heights[i]);
    hmax = std::max(hmax, heights[i]);
  }
  const double bin = 0.01;
  const int nbins = static_cast<int>((hmax - hmin) / bin) + 1;
  std::vector<double> hist(nbins, 0.0);
  for (double hh : heights) hist[static_cast<int>((hh - hmin) / bin)] += 1.0;
  std::vector<double> smooth(nbins, 0.0);
  for (int b = 0; b < nbins; ++b) {
    for (int k = -1; k <= 1; ++k) {
      if (b + k >= 0 && b + k < nbins) smooth[b] += hist[b + k];
    }
  }
  const double peak = *std::max_element(smooth.begin(), smooth.end());
  int seed_bin = -1;
  for (int b = 0; b < nbins; ++b) {
    if (smooth[b] >= 0.15 * peak) {
      // Climb to the local maximum of this lowest dense layer.
      seed_bin = b;
      while (seed_bin + 1 < nbins && smooth[seed_bin + 1] >= smooth[seed_bin]) ++seed_bin;
      break;
    }
  }
  if (seed_bin < 0) throw std::runtime_error("ReferenceFloorWorld: no floor layer");
  const double seed_h = hmin + (seed_bin + 0.5) * bin;
  std::vector<Eigen::Vector3d> cand;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (std::abs(heights[i] - seed_h) < 0.08) cand.push_back(pts[i]);
  }
  if (cand.size() < 100) throw std::runtime_error("ReferenceFloorWorld: sparse floor layer");
  Plane floor;
  if (RansacPlaneInCone(cand, up, 5.0, 0.015, 1000, 3, &floor) == 0) {
    throw std::runtime_error("ReferenceFloorWorld: no floor plane");
  }
  floor = RefinePlane(pts, floor, up, {0.03, 0.02, 0.015, 0.015});
  // Frame-balanced final fit: the per-frame floors disagree by a few cm and ~1-2 deg (pose and
  // depth-calibration errors), so every frame gets the same total weight and the band is wide
  // enough to hold every frame's floor.
  const double band = 0.05;
  for (int it = 0; it < 3; ++it) {
    std::vector<double> per_frame(frames.size(), 0.0);
    for (size_t i = 0; i < pts.size(); ++i) {
      if (std::abs(floor.SignedDistance(pts[i])) < band) per_frame[frame_of[i]] += 1.0;
    }
    PlaneStats stats;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (std::abs(floor.SignedDistance(pts[i])) < band)
        stats.Add(pts[i], 1.0 / per_frame[frame_of[i]]);
    }
    const auto fit = stats.Fit();
    if (!fit) break;
    Eigen::Vector3d n = fit->plane.normal;
    if (n.dot(up) < 0) n = -n;
    floor = Plane::FromPointNormal(fit->centroid, n);
  }
  return floor;
}

/// True when one of `planes` (camera frame of `frame`) matches `floor_world` transformed into
/// that camera: normals within `angle_tol_deg` degrees and offsets d within `offset_tol_m`
/// metres. Precondition: frame.T_world_camera is set.
inline bool FloorFound(const std::vector<DetectedPlane>& planes, const RgbdFrame& frame,
                       const Plane& floor_world, double angle_tol_deg = 2.0,
                       double offset_tol_m = 0.03) {
  if (!frame.T_world_camera) throw std::invalid_argument("FloorFound: frame has no pose");
  const Plane floor_cam = floor_world.Transformed(frame.T_world_camera->inverse())
                              .OrientedToward(Eigen::Vector3d::Zero());
  for (const auto& p : planes) {
    const Plane q = p.plane_cam.OrientedToward(Eigen::Vector3d::Zero());
    if (q.AngleDeg(floor_cam) <= angle_tol_deg && std::abs(q.d - floor_cam.d) <= offset_tol_m) {
      return true;
    }
  }
  return false;
}

}  // namespace strux::testing
