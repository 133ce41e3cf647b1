#pragma once
/// \file map_observations.hpp
/// From one frame's pipeline result to the building map's input (mapping::FrameObservations):
/// every piece of every component and every labelled rejected plane, moved into the world
/// frame with its inlier sums and its footprint, plus a coarse depth grid for the map's
/// "should have been visible" test.

#include <optional>
#include <stdexcept>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/sensor.hpp"
#include "strux/mapping/map_types.hpp"
#include "strux/pipeline/map_config.hpp"
#include "strux/pipeline/pipeline.hpp"

namespace strux::pipeline {

/// The map's input from one frame; std::nullopt when the frame has no pose. `up_world` is the
/// unit up of the world frame when known (dataset gravity), else the frame's up (result.up_cam)
/// is moved into the world. Pieces: one observation per geometric plane of each component
/// (planes of rejected components as votes when config.rejected_votes).
std::optional<mapping::FrameObservations> MakeFrameObservations(
    const RgbdFrame& frame, const FrameResult& result, const SensorConfig& sensor,
    const std::optional<Eigen::Vector3d>& up_world, const MapObservationConfig& config = {});

/// Gap (metres) that separates a footprint's isolated end samples from the rest, and the largest
/// share of the samples such an end may hold (FootprintCam drops them).
inline constexpr double kFootprintGapM = 0.3;
inline constexpr double kFootprintMaxOutliers = 0.1;

/// Convex outline of the samples of `pixels` (full-resolution row-major indices into
/// `frame.depth`) projected on `plane_cam`, in the camera frame; empty for fewer than three
/// valid samples. At most `max_samples` evenly spaced pixels are used. Samples at either end of
/// either in-plane axis that a gap of more than kFootprintGapM separates from the rest (at most
/// kFootprintMaxOutliers of them) are dropped first: the strip of another surface that a plane's
/// inlier test takes along their intersection line.
std::vector<Eigen::Vector3d> FootprintCam(const RgbdFrame& frame,
                                          const std::vector<int32_t>& pixels,
                                          const Plane& plane_cam, int max_samples);

/// Coarse depth grid of `frame` for the map's visibility test: cells of about `cell_deg`
/// degrees, each the nearest valid depth (metres) in its block (sampled every other pixel for
/// blocks of 4 pixels or more; 0 = none, or beyond the sensor's max_depth_m).
mapping::VisibilityGrid MakeVisibilityGrid(const RgbdFrame& frame, const SensorConfig& sensor,
                                           double cell_deg);

}  // namespace strux::pipeline
