#pragma once
/// \file redkitchen.hpp
/// Test and benchmark support for the real 7-Scenes "redkitchen" frames 150-199 in
/// STRUX_SHARED_DATA_DIR/redkitchen-150-199: loading them as RgbdFrames, computing the reference
/// floor plane in the world frame from all frames, and checking a frame's detected planes
/// against it (both through eval/floor_reference.hpp, shared with `strux eval floor`).
/// Header-only; uses OpenCV imgcodecs (tests and benchmarks only, never the core).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "eval/floor_reference.hpp"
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

/// The reference floor plane in the world frame of the poses, fitted to the data of all
/// `frames` (those with a pose): eval::FitReferenceFloorWorld (eval/floor_reference.hpp, the
/// same fit `strux eval floor` uses on posed real data). The normal points up. Throws
/// std::runtime_error when no floor layer exists.
inline Plane ReferenceFloorWorld(const std::vector<RgbdFrame>& frames) {
  return eval::FitReferenceFloorWorld(frames);
}

/// True when one of `planes` (camera frame of `frame`) matches `floor_world` transformed into
/// that camera: normals within `angle_tol_deg` degrees and offsets d within `offset_tol_m`
/// metres (eval::BestPlaneMatch). Precondition: frame.T_world_camera is set.
inline bool FloorFound(const std::vector<DetectedPlane>& planes, const RgbdFrame& frame,
                       const Plane& floor_world, double angle_tol_deg = 2.0,
                       double offset_tol_m = 0.03) {
  if (!frame.T_world_camera) throw std::invalid_argument("FloorFound: frame has no pose");
  const Plane floor_cam = floor_world.Transformed(frame.T_world_camera->inverse());
  std::vector<Plane> cam;
  for (const auto& p : planes) cam.push_back(p.plane_cam);
  return eval::BestPlaneMatch(cam, floor_cam, angle_tol_deg, offset_tol_m).within;
}

}  // namespace strux::testing
