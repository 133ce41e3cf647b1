#pragma once
/// Shared helpers for the simulator tests.
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "synth/renderer.hpp"

namespace strux::synth::testing {

/// An empty folder strux_<suite>_<name>_<pid> under the system's temporary folder.
inline std::filesystem::path TempDir(const std::string& suite, const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() /
      ("strux_" + suite + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// The bytes of file `p` (empty when it cannot be read).
inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A small render configuration (160 x 120, intrinsics scaled from the 640 x 480 default).
inline RenderConfig SmallConfig() {
  RenderConfig c;
  const PinholeCamera cam = PinholeCamera{}.Scaled(160, 120);
  c.fx = cam.fx;
  c.fy = cam.fy;
  c.cx = cam.cx;
  c.cy = cam.cy;
  c.width = cam.width;
  c.height = cam.height;
  return c;
}

/// Camera-to-world pose at `eye` looking at `target` (world z up, camera y down).
inline Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace strux::synth::testing
