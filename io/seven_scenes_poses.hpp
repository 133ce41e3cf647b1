#pragma once
/// \file seven_scenes_poses.hpp
/// The ground-truth trajectory of a 7-Scenes folder: one frame-NNNNNN.pose.txt per frame, a 4x4
/// row-major camera-to-world matrix (metres). 7-Scenes has no timestamps; frame N gets N / 30 s
/// (Kinect v1 at 30 Hz), as the dataset reader (io/dataset.hpp) and `strux slam` give them.

#include <Eigen/Geometry>
#include <istream>
#include <string>

#include "io/errors.hpp"
#include "io/trajectory.hpp"

namespace strux::io {

/// Reads one 4x4 row-major camera-to-world pose file (ScanNet pose/N.txt, 7-Scenes
/// frame-N.pose.txt), re-orthonormalising the rotation. Throws BadFrameError naming the file when
/// it is missing, is not 16 numbers, has non-finite values or is not a rigid transform.
/// (Defined in io/dataset.cpp, where the dataset readers use it.)
Eigen::Isometry3d ReadPoseMatrix(const std::string& path);

/// ReadPoseMatrix on text from `in`; `path` names it in errors.
Eigen::Isometry3d ParsePoseMatrix(std::istream& in, const std::string& path);

/// Reads every `frame-NNNNNN.pose.txt` of the 7-Scenes folder `dir` as a trajectory sorted by
/// frame number: timestamp N / 30 s, T_world_camera from the file, `line` 0, `path` = dir.
/// Throws BadDatasetError when `dir` is not a folder or holds no pose files, and BadFrameError
/// naming the pose file that is not 16 finite numbers of a rigid transform.
Trajectory ReadSevenScenesPoses(const std::string& dir);

}  // namespace strux::io
