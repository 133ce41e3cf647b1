#pragma once
/// \file posed_dataset.hpp
/// A dataset whose camera poses come from a TUM trajectory file (`strux map --poses FILE`: an
/// estimated trajectory, e.g. from a SLAM) instead of the dataset's own ground truth.

#include <memory>
#include <string>

#include "io/dataset.hpp"
#include "io/trajectory.hpp"

namespace strux::io {

/// Wraps `base` so that every frame's T_world_camera is the trajectory's pose at the frame's
/// timestamp (interpolated; none outside the trajectory's time range, more than `max_gap_s`
/// from its ends). The dataset's gravity is dropped (the trajectory has its own world frame).
/// Throws BadDatasetError naming the file (and line) for a missing file, a malformed line or a
/// non-finite pose.
std::unique_ptr<Dataset> WithTrajectory(std::unique_ptr<Dataset> base, const std::string& path,
                                        double max_gap_s = 0.05);

/// For a dataset made by WithTrajectory: throws BadDatasetError naming the trajectory file when
/// it holds fewer poses than `selected_frames` (the frames a run will read). Other datasets pass.
void CheckPoseCount(const Dataset& posed, size_t selected_frames);

}  // namespace strux::io
