#pragma once
/// \file trajectory_plot.hpp
/// `strux eval ate --plot FILE`: both trajectories seen from above, in the ground-truth world
/// frame after alignment. The view drops the axis along which the ground truth extends least
/// (z for a TUM motion-capture frame, usually y for 7-Scenes); the picture names the two axes
/// shown. Ground truth in black, the aligned estimate in blue, the ATE residual of each
/// associated pair as a thin red line, with a legend, axis ticks and a scale bar in metres.

#include <string>

#include "eval/trajectory_eval.hpp"
#include "io/trajectory.hpp"

namespace strux::eval {

/// The two world axes (0 = x, 1 = y, 2 = z) a plot shows: horizontal < vertical.
struct PlotAxes {
  int horizontal = 0;
  int vertical = 1;
};

/// The two axes of largest extent (max - min) of the ground-truth positions, in index order.
PlotAxes ChoosePlotAxes(const io::Trajectory& gt);

/// The plot as SVG text (1000 x 800 user units), hand-written.
std::string TrajectoryPlotSvg(const io::Trajectory& gt, const io::Trajectory& est,
                              const TrajectoryMetrics& metrics);

/// Writes the plot to `path`: SVG when it ends in ".svg", PNG (OpenCV, 1000 x 800 px) when it
/// ends in ".png"; atomically (temp file + rename). `gt`, `est` and `metrics` are those given to
/// and returned by EvaluateTrajectory. Throws io::InputError naming the file for another
/// extension or when it cannot be written.
void WriteTrajectoryPlot(const io::Trajectory& gt, const io::Trajectory& est,
                         const TrajectoryMetrics& metrics, const std::string& path);

}  // namespace strux::eval
