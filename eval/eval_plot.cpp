/// \file eval_plot.cpp
/// The charts of `strux eval frames --plot`, drawn on plot::CvCanvas.
#include "eval/eval_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "io/errors.hpp"
#include "io/scene_graph_io.hpp"

namespace strux::eval {
namespace {

namespace fs = std::filesystem;
using plot::Anchor;
using plot::Rgb;
using V2 = Eigen::Vector2d;

const Rgb kBlack{0, 0, 0}, kGridGrey{225, 225, 225}, kAxisGrey{90, 90, 90};
constexpr double kTitleSize = 20, kLabelSize = 16, kTickSize = 15;

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

/// A row of coloured squares with labels, starting at (x, y) (text baseline).
void Legend(plot::CvCanvas& c, double x, double y,
            const std::vector<std::pair<Rgb, std::string>>& items) {
  for (const auto& [color, label] : items) {
    c.FillRect({x, y - 13}, {x + 16, y + 1}, color);
    c.Text({x + 22, y}, label, kLabelSize, kBlack, Anchor::kStart);
    x += 22 + c.TextWidth(label, kLabelSize) + 28;
  }
}

/// Horizontal grid lines and labels of the values lo..hi (step) mapped by `to_y`.
template <class ToY>
void YTicks(plot::CvCanvas& c, double left, double right, double lo, double hi, double step,
            int digits, ToY to_y) {
  for (double v = lo; v <= hi + 1e-9; v += step) {
    const double y = to_y(v);
    c.Line({left, y}, {right, y}, kGridGrey, 1);
    c.Text({left - 8, y + 5}, Fixed(std::abs(v), digits), kTickSize, kBlack, Anchor::kEnd);
  }
}

Counts SumClass(const std::vector<SequenceResult>& results, const std::string& label) {
  Counts t;
  for (const auto& r : results) {
    const auto it = r.per_class.find(label);
    if (it != r.per_class.end()) t += it->second;
  }
  return t;
}

/// One group of three bars (precision, recall, F1) centred at `x`, with values and a caption.
void BarGroup(plot::CvCanvas& c, double x, double bottom, double height, const std::string& name,
              const Counts& k) {
  const double bar_w = 46;
  const double values[3] = {k.Precision(), k.Recall(), k.F1()};
  const Rgb colors[3] = {kPrecisionColor, kRecallColor, kF1Color};
  for (int b = 0; b < 3; ++b) {
    const double x0 = x + (b - 1.5) * bar_w + 2;
    const double top = bottom - values[b] * height;
    c.FillRect({x0, top}, {x0 + bar_w - 4, bottom}, colors[b]);
    c.Text({x0 + 0.5 * (bar_w - 4), top - 6}, Fixed(values[b], 2), kTickSize, kBlack,
           Anchor::kMiddle);
  }
  c.Text({x, bottom + 24}, name, kLabelSize, kBlack, Anchor::kMiddle);
  c.Text({x, bottom + 46},
         "TP " + std::to_string(k.tp) + "  FN " + std::to_string(k.fn) + "  FP " +
             std::to_string(k.fp),
         kTickSize, kAxisGrey, Anchor::kMiddle);
}

/// Found (bottom) and missed (stacked) upwards from `zero_y`, false positives downwards.
void FrameBars(plot::CvCanvas& c, double x0, double x1, double zero_y, double px_per_unit,
               const Counts& k) {
  // FillRect covers both end pixels: a bar of x1 - x0 - 2 leaves a 1-px gap to the next one.
  const double w = std::max(0.0, x1 - x0 - (x1 - x0 > 4 ? 2.0 : 1.0));
  const double found_top = zero_y - k.tp * px_per_unit;
  const double missed_top = found_top - k.fn * px_per_unit;
  if (k.tp > 0) c.FillRect({x0, found_top}, {x0 + w, zero_y}, kFoundColor);
  if (k.fn > 0) c.FillRect({x0, missed_top}, {x0 + w, found_top}, kMissedColor);
  if (k.fp > 0)
    c.FillRect({x0, zero_y}, {x0 + w, zero_y + k.fp * px_per_unit}, kFalsePositiveColor);
}

}  // namespace

std::string ClassChartPng(const std::vector<SequenceResult>& results, const std::string& path) {
  if (results.empty()) throw std::invalid_argument("ClassChartPng: no sequence");
  constexpr double kLeft = 80, kRight = 780, kTop = 80, kBottom = 380;
  plot::CvCanvas c(kClassChartWidth, kClassChartHeight);
  Counts all;
  size_t frames = 0;
  for (const auto& r : results) all += r.counts, frames += r.frames;
  const std::string what = results.size() == 1 ? "sequence " + results.front().sequence
                                               : std::to_string(results.size()) + " sequences";
  c.Text({kLeft, 32}, "Precision, recall and F1 per class", kTitleSize, kBlack, Anchor::kStart);
  c.Text({kLeft, 56}, what + ", " + std::to_string(frames) + " frames (frame level)", kLabelSize,
         kAxisGrey, Anchor::kStart);
  const double h = kBottom - kTop;
  YTicks(c, kLeft, kRight, 0.0, 1.0, 0.2, 1, [&](double v) { return kBottom - v * h; });
  const std::pair<std::string, Counts> groups[3] = {
      {"wall", SumClass(results, "wall")}, {"floor", SumClass(results, "floor")}, {"all", all}};
  for (int g = 0; g < 3; ++g)
    BarGroup(c, kLeft + (g + 0.5) * (kRight - kLeft) / 3.0, kBottom, h, groups[g].first,
             groups[g].second);
  c.Line({kLeft, kBottom}, {kRight, kBottom}, kBlack, 1);
  c.Line({kLeft, kTop}, {kLeft, kBottom}, kBlack, 1);
  Legend(c, kLeft, kClassChartHeight - 22,
         {{kPrecisionColor, "precision"}, {kRecallColor, "recall"}, {kF1Color, "F1"}});
  return c.EncodePng(path);
}

std::string TimelinePng(const SequenceResult& r, const std::string& path) {
  if (r.per_frame.empty()) throw std::invalid_argument("TimelinePng: no frame");
  constexpr double kLeft = 80, kRight = 1080, kTop = 80, kBottom = 400;
  plot::CvCanvas c(kTimelineWidth, kTimelineHeight);
  long up = 1, down = 0;  // the largest stack above and below the axis
  for (const auto& f : r.per_frame) {
    up = std::max(up, f.counts.tp + f.counts.fn);
    down = std::max(down, f.counts.fp);
  }
  const double px_per_unit = (kBottom - kTop) / static_cast<double>(up + down);
  const double zero_y = kTop + up * px_per_unit;
  const double step = std::max(1.0, plot::NiceStep(std::max(1.0, (up + down) / 5.0)));
  YTicks(c, kLeft, kRight, 0.0, static_cast<double>(up), step, 0,
         [&](double v) { return zero_y - v * px_per_unit; });
  if (down > 0)
    YTicks(c, kLeft, kRight, step, static_cast<double>(down), step, 0,
           [&](double v) { return zero_y + v * px_per_unit; });
  const size_t n = r.per_frame.size();
  const double w = (kRight - kLeft) / static_cast<double>(n);
  for (size_t i = 0; i < n; ++i)
    FrameBars(c, kLeft + i * w, kLeft + (i + 1) * w, zero_y, px_per_unit, r.per_frame[i].counts);
  // About eight frame-index ticks along the bottom.
  const size_t every = std::max<size_t>(1, (n + 7) / 8);
  for (size_t i = 0; i < n; i += every) {
    const double x = kLeft + (i + 0.5) * w;
    c.Line({x, kBottom}, {x, kBottom + 5}, kBlack, 1);
    c.Text({x, kBottom + 22}, std::to_string(r.per_frame[i].frame), kTickSize, kBlack,
           Anchor::kMiddle);
  }
  c.Line({kLeft, zero_y}, {kRight, zero_y}, kBlack, 1);
  c.Line({kLeft, kTop}, {kLeft, kBottom}, kBlack, 1);
  c.Text({0.5 * (kLeft + kRight), kBottom + 44}, "frame", kLabelSize, kBlack, Anchor::kMiddle);
  c.Text({kLeft, 32}, "Components per frame: " + r.sequence, kTitleSize, kBlack, Anchor::kStart);
  c.Text({kLeft, 56},
         "found " + std::to_string(r.counts.tp) + ", missed " + std::to_string(r.counts.fn) +
             ", false positives " + std::to_string(r.counts.fp) + " over " + std::to_string(n) +
             " frames (false positives below the axis)",
         kLabelSize, kAxisGrey, Anchor::kStart);
  Legend(c, kLeft, kTimelineHeight - 22,
         {{kFoundColor, "found (TP)"},
          {kMissedColor, "missed (FN)"},
          {kFalsePositiveColor, "false positive (FP)"}});
  return c.EncodePng(path);
}

std::vector<std::string> WriteFramePlots(const std::vector<SequenceResult>& results,
                                         const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::InputError(dir, "cannot create folder: " + ec.message());
  std::vector<std::string> written;
  const std::string bars = (fs::path(dir) / "per_class.png").string();
  io::WriteFileAtomically(bars, ClassChartPng(results, bars));
  written.push_back(bars);
  for (const auto& r : results) {
    const std::string name =
        results.size() == 1 ? "timeline.png" : "timeline_" + r.sequence + ".png";
    const std::string path = (fs::path(dir) / name).string();
    io::WriteFileAtomically(path, TimelinePng(r, path));
    written.push_back(path);
  }
  return written;
}

}  // namespace strux::eval
