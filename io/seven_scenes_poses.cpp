#include "io/seven_scenes_poses.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

namespace strux::io {
namespace {

namespace fs = std::filesystem;

/// The frame number N of "frame-N.pose.txt" (N all digits), or -1 for any other name.
long PoseFileNumber(const std::string& name) {
  static const std::string kPrefix = "frame-", kSuffix = ".pose.txt";
  if (name.size() <= kPrefix.size() + kSuffix.size() || name.rfind(kPrefix, 0) != 0 ||
      name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
    return -1;
  }
  const std::string num =
      name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  if (!std::all_of(num.begin(), num.end(), [](unsigned char c) { return std::isdigit(c); }))
    return -1;
  return std::strtol(num.c_str(), nullptr, 10);
}

}  // namespace

Trajectory ReadSevenScenesPoses(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw BadDatasetError(dir, "not a folder");
  std::vector<std::pair<long, std::string>> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const long n = PoseFileNumber(entry.path().filename().string());
    if (n >= 0) files.emplace_back(n, entry.path().string());
  }
  if (ec) throw BadDatasetError(dir, "cannot list folder: " + ec.message());
  if (files.empty()) throw BadDatasetError(dir, "no frame-NNNNNN.pose.txt files");
  std::sort(files.begin(), files.end());
  Trajectory traj;
  traj.path = dir;
  for (const auto& [n, path] : files) {
    const Eigen::Isometry3d T_world_camera = ReadPoseMatrix(path);
    StampedPose p;
    p.timestamp = static_cast<double>(n) / 30.0;  // Kinect v1 at 30 Hz.
    p.t_world_camera = T_world_camera.translation();
    p.q_world_camera = Eigen::Quaterniond(T_world_camera.linear()).normalized();
    traj.samples.push_back(p);
  }
  return traj;
}

}  // namespace strux::io
