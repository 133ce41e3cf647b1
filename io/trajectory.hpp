#pragma once
/// \file trajectory.hpp
/// TUM-format trajectories ("timestamp tx ty tz qx qy qz qw" per line, camera-to-world, metres)
/// and pose interpolation at arbitrary times.

#include <Eigen/Geometry>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "io/errors.hpp"

namespace strux::io {

/// One trajectory sample. `finite` is false when the line held NaN/inf or a zero quaternion;
/// such samples are kept so that frames interpolated from them can be reported as bad.
struct StampedPose {
  double timestamp = 0.0;                                              ///< Seconds.
  Eigen::Vector3d t_world_camera = Eigen::Vector3d::Zero();            ///< Translation, metres.
  Eigen::Quaterniond q_world_camera = Eigen::Quaterniond::Identity();  ///< Unit rotation.
  bool finite = true;  ///< All values finite and the quaternion non-zero.
  int line = 0;        ///< 1-based line number in the file.
  std::string
      problem;  ///< Why the sample is unusable ("quaternion has zero norm"); empty if finite.
};

/// A trajectory read from a file, samples sorted by timestamp.
struct Trajectory {
  std::string path;                  ///< File it was read from.
  std::vector<StampedPose> samples;  ///< Sorted by timestamp.
};

/// Reads a TUM trajectory file (comment lines start with #). Throws BadDatasetError naming the
/// file (and line) for a missing or non-regular file (FIFOs are refused without being opened), a
/// line that is not 8 numbers, a non-finite timestamp, and timestamps that do not increase: a
/// repeated timestamp ("duplicate timestamp", or "conflicting poses" when the poses differ) or
/// one smaller than the line before.
Trajectory ReadTumTrajectory(const std::string& path);

/// ReadTumTrajectory on text from a stream; `path` names it in errors and in the result.
Trajectory ParseTumTrajectory(std::istream& in, const std::string& path);

/// A pose looked up in a trajectory.
struct InterpolatedPose {
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< Empty outside the trajectory's range.
  std::string problem;  ///< Non-empty ("line N: ...") when a bracketing sample is non-finite.
};

/// The pose at time `t` (s): linear interpolation of the translation and slerp of the rotation
/// between the two samples bracketing `t`. No pose before the first or after the last sample.
InterpolatedPose InterpolatePose(const Trajectory& trajectory, double t);

/// One TUM trajectory line "timestamp tx ty tz qx qy qz qw\n" of a camera-to-world pose (the
/// format WriteTumTrajectory writes).
std::string TumTrajectoryLine(double timestamp, const Eigen::Vector3d& t_world_camera,
                              const Eigen::Quaterniond& q_world_camera);
/// The same for a camera-to-world isometry.
inline std::string TumTrajectoryLine(double timestamp, const Eigen::Isometry3d& T_world_camera) {
  return TumTrajectoryLine(timestamp, T_world_camera.translation(),
                           Eigen::Quaterniond(T_world_camera.linear()));
}

/// Writes `samples` as a TUM trajectory file. Throws InputError when it cannot be written.
void WriteTumTrajectory(const std::string& path, const std::vector<StampedPose>& samples);

}  // namespace strux::io
