#pragma once
/// \file eval_plot.hpp
/// `strux eval frames --plot DIR`: PNG charts of the frame-level metrics (OpenCV, through
/// plot_canvas.hpp as the trajectory plot): a per-class bar chart of precision, recall and F1
/// (wall, floor, all) and a per-frame timeline of the components found (true positives) and
/// missed (false negatives) above the axis and the false positives below it.

#include <string>
#include <vector>

#include "eval/plot_canvas.hpp"
#include "eval/synth_eval.hpp"

namespace strux::eval {

/// Size of the bar chart, pixels.
constexpr int kClassChartWidth = 800, kClassChartHeight = 500;
/// Size of the timeline, pixels.
constexpr int kTimelineWidth = 1100, kTimelineHeight = 500;

/// Colours of the bars: precision, recall, F1; found, missed, false positives.
constexpr plot::Rgb kPrecisionColor{70, 110, 200}, kRecallColor{230, 150, 40},
    kF1Color{60, 160, 90}, kFoundColor{60, 160, 90}, kMissedColor{215, 50, 50},
    kFalsePositiveColor{240, 160, 40};

/// The bar chart of `results` summed (per class and all) as PNG bytes; `path` names the file in
/// errors. Throws std::invalid_argument when `results` is empty.
std::string ClassChartPng(const std::vector<SequenceResult>& results, const std::string& path);

/// The timeline of one sequence's per_frame counts as PNG bytes. Throws std::invalid_argument
/// when it has no frame.
std::string TimelinePng(const SequenceResult& result, const std::string& path);

/// Writes DIR/per_class.png and DIR/timeline.png (DIR/timeline_<sequence>.png each when there
/// are several sequences), creating DIR; returns the paths written. Throws io::InputError
/// naming the folder or file when that fails.
std::vector<std::string> WriteFramePlots(const std::vector<SequenceResult>& results,
                                         const std::string& dir);

}  // namespace strux::eval
