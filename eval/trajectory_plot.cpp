#include "eval/trajectory_plot.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "eval/plot_canvas.hpp"
#include "io/errors.hpp"
#include "io/scene_graph_io.hpp"

namespace strux::eval {
namespace {

constexpr int kWidth = 1000, kHeight = 800;
// Plot area in pixels: title above, legend and scale bar below, tick labels on the left.
constexpr double kLeft = 90, kRight = 970, kTop = 70, kBottom = 690;
const char* const kAxisNames[3] = {"x", "y", "z"};

using plot::Anchor;
using plot::Canvas;
using plot::NiceStep;
using plot::Rgb;
const Rgb kBlack{0, 0, 0}, kGrey{150, 150, 150}, kBlue{30, 90, 220}, kRed{220, 40, 40};

std::string SvgColor(Rgb c) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

std::string SvgEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '&')
      out += "&amp;";
    else if (ch == '<')
      out += "&lt;";
    else if (ch == '>')
      out += "&gt;";
    else if (ch == '"')
      out += "&quot;";
    else
      out += ch;
  }
  return out;
}

class SvgCanvas : public Canvas {
 public:
  SvgCanvas() {
    out_ =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
        "width=\"" +
        std::to_string(kWidth) + "\" height=\"" + std::to_string(kHeight) + "\" viewBox=\"0 0 " +
        std::to_string(kWidth) + " " + std::to_string(kHeight) +
        "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n<rect width=\"100%\" "
        "height=\"100%\" fill=\"#ffffff\"/>\n";
  }
  void Polyline(const std::vector<Eigen::Vector2d>& px, Rgb c, double width) override {
    out_ += "<polyline fill=\"none\" stroke-linejoin=\"round\" stroke=\"" + SvgColor(c) +
            "\" stroke-width=\"" + Num(width) + "\" points=\"";
    for (const auto& p : px) out_ += Num(p.x()) + "," + Num(p.y()) + " ";
    out_ += "\"/>\n";
  }
  void Circle(const Eigen::Vector2d& px, double radius, Rgb c) override {
    out_ += "<circle cx=\"" + Num(px.x()) + "\" cy=\"" + Num(px.y()) + "\" r=\"" + Num(radius) +
            "\" fill=\"" + SvgColor(c) + "\"/>\n";
  }
  void Text(const Eigen::Vector2d& px, const std::string& s, double size, Rgb c,
            Anchor anchor) override {
    const char* a = anchor == Anchor::kStart    ? "start"
                    : anchor == Anchor::kMiddle ? "middle"
                                                : "end";
    out_ += "<text x=\"" + Num(px.x()) + "\" y=\"" + Num(px.y()) + "\" font-size=\"" + Num(size) +
            "\" text-anchor=\"" + a + "\" fill=\"" + SvgColor(c) + "\">" + SvgEscape(s) +
            "</text>\n";
  }
  double TextWidth(const std::string& s, double size) const override {
    return 0.58 * size * static_cast<double>(s.size());  // DejaVu Sans' mean advance
  }
  std::string Finish() { return out_ + "</svg>\n"; }

 private:
  static std::string Num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.1f", v);
    return buf;
  }
  std::string out_;
};

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

/// Maps world (horizontal, vertical) metres to plot pixels with one scale for both axes.
struct View {
  Eigen::Vector2d lo, hi;  ///< World bounds shown, metres.
  double px_per_m = 1.0;
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& w) const {
    return {kLeft + (w.x() - lo.x()) * px_per_m, kBottom - (w.y() - lo.y()) * px_per_m};
  }
};

View FitView(const std::vector<std::vector<Eigen::Vector2d>>& lines) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const auto& line : lines)
    for (const auto& p : line) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const Eigen::Vector2d size((kRight - kLeft) * 0.92, (kBottom - kTop) * 0.92);
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-3);
  View v;
  v.px_per_m = std::min(size.x() / extent.x(), size.y() / extent.y());
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const Eigen::Vector2d half(0.5 * (kRight - kLeft) / v.px_per_m,
                             0.5 * (kBottom - kTop) / v.px_per_m);
  v.lo = centre - half;
  v.hi = centre + half;
  return v;
}

/// The positions of `traj` (mapped by `map`) projected on `axes`, split where the time gap
/// exceeds twice the median sample interval (as evaluate_ate.py's plot).
template <class Map>
std::vector<std::vector<Eigen::Vector2d>> Polylines(const io::Trajectory& traj, PlotAxes axes,
                                                    Map map) {
  std::vector<double> dt;
  for (size_t i = 1; i < traj.samples.size(); ++i)
    dt.push_back(traj.samples[i].timestamp - traj.samples[i - 1].timestamp);
  std::sort(dt.begin(), dt.end());
  const double max_gap = dt.empty() ? 0.0 : 2.0 * dt[dt.size() / 2];
  std::vector<std::vector<Eigen::Vector2d>> lines(1);
  for (size_t i = 0; i < traj.samples.size(); ++i) {
    if (i > 0 && traj.samples[i].timestamp - traj.samples[i - 1].timestamp > max_gap)
      lines.emplace_back();
    const Eigen::Vector3d p = map(traj.samples[i].t_world_camera);
    lines.back().emplace_back(p[axes.horizontal], p[axes.vertical]);
  }
  return lines;
}

/// Frame, ticks and tick labels of both axes, and the axis names.
void DrawAxes(Canvas& c, const View& v, PlotAxes axes) {
  const double step = NiceStep((v.hi.x() - v.lo.x()) / 6.0);
  for (int a = 0; a < 2; ++a) {
    for (double w = std::ceil(v.lo[a] / step) * step; w <= v.hi[a]; w += step) {
      const Eigen::Vector2d p =
          v.ToPixel(a == 0 ? Eigen::Vector2d(w, v.lo.y()) : Eigen::Vector2d(v.lo.x(), w));
      if (a == 0) {
        c.Line({p.x(), kTop}, {p.x(), kBottom}, Rgb{232, 232, 232}, 1);
        c.Text({p.x(), kBottom + 20}, Metres(w), 15, kBlack, Anchor::kMiddle);
      } else {
        c.Line({kLeft, p.y()}, {kRight, p.y()}, Rgb{232, 232, 232}, 1);
        c.Text({kLeft - 8, p.y() + 5}, Metres(w), 15, kBlack, Anchor::kEnd);
      }
    }
  }
  c.Polyline({{kLeft, kTop}, {kRight, kTop}, {kRight, kBottom}, {kLeft, kBottom}, {kLeft, kTop}},
             kBlack, 1);
  c.Text({0.5 * (kLeft + kRight), kBottom + 42}, std::string(kAxisNames[axes.horizontal]) + " [m]",
         17, kBlack, Anchor::kMiddle);
  c.Text({kLeft - 8, kTop - 10}, std::string(kAxisNames[axes.vertical]) + " [m]", 17, kBlack,
         Anchor::kEnd);
}

/// Legend (line samples with labels), below the plot area.
void DrawLegend(Canvas& c, const TrajectoryMetrics& m) {
  const double y = kBottom + 80;
  const struct {
    Rgb color;
    double width;
    std::string label;
  } items[] = {{kBlack, 2, "ground truth (" + std::to_string(m.gt_poses) + " poses)"},
               {kBlue, 2, "estimate, aligned (" + std::to_string(m.est_poses) + " poses)"},
               {kRed, 1, "ATE residual (" + std::to_string(m.pairs.size()) + " pairs)"}};
  double x = kLeft;
  for (const auto& item : items) {
    c.Line({x, y - 5}, {x + 30, y - 5}, item.color, item.width + 1);
    c.Text({x + 38, y}, item.label, 16, kBlack, Anchor::kStart);
    x += 38 + c.TextWidth(item.label, 16) + 30;
  }
}

/// A scale bar of a round length in metres, top right above the plot area.
void DrawScaleBar(Canvas& c, const View& v) {
  const double y = kTop - 22;
  const double bar_m = NiceStep(0.2 * (v.hi.x() - v.lo.x()));
  const double bar_px = bar_m * v.px_per_m;
  c.Polyline(
      {{kRight - bar_px, y - 11}, {kRight - bar_px, y - 5}, {kRight, y - 5}, {kRight, y - 11}},
      kBlack, 2);
  c.Text({kRight - 0.5 * bar_px, y - 16}, "scale: " + Metres(bar_m) + " m", 16, kBlack,
         Anchor::kMiddle);
}

void DrawPlot(Canvas& c, const io::Trajectory& gt, const io::Trajectory& est,
              const TrajectoryMetrics& m) {
  const PlotAxes axes = ChoosePlotAxes(gt);
  const auto identity = [](const Eigen::Vector3d& p) { return p; };
  const auto aligned = [&m](const Eigen::Vector3d& p) { return m.alignment.Apply(p); };
  const auto gt_lines = Polylines(gt, axes, identity);
  const auto est_lines = Polylines(est, axes, aligned);
  std::vector<std::vector<Eigen::Vector2d>> all = gt_lines;
  all.insert(all.end(), est_lines.begin(), est_lines.end());
  const View v = FitView(all);
  DrawAxes(c, v, axes);
  auto to_px = [&v](std::vector<Eigen::Vector2d> line) {
    for (auto& p : line) p = v.ToPixel(p);
    return line;
  };
  for (const TimePair& p : m.pairs) {
    const Eigen::Vector3d g = gt.samples[p.gt].t_world_camera;
    const Eigen::Vector3d e = m.alignment.Apply(est.samples[p.est].t_world_camera);
    c.Line(v.ToPixel({g[axes.horizontal], g[axes.vertical]}),
           v.ToPixel({e[axes.horizontal], e[axes.vertical]}), kRed, 1);
  }
  for (const auto& line : gt_lines) c.Polyline(to_px(line), kBlack, 2);
  for (const auto& line : est_lines) c.Polyline(to_px(line), kBlue, 2);
  c.Circle(v.ToPixel(gt_lines.front().front()), 5, kGrey);
  char title[256];
  std::snprintf(title, sizeof(title), "Top view: %s-%s plane of the ground-truth frame",
                kAxisNames[axes.horizontal], kAxisNames[axes.vertical]);
  c.Text({kLeft, 24}, title, 20, kBlack, Anchor::kStart);
  std::snprintf(title, sizeof(title), "ATE RMSE %.4f m [%.1f %% tracked], %s alignment%s",
                m.ate_m.rmse, 100.0 * m.tracked_share, m.config.with_scale ? "sim(3)" : "SE(3)",
                " (grey dot: start)");
  c.Text({kLeft, 46}, title, 16, kBlack, Anchor::kStart);
  DrawLegend(c, m);
  DrawScaleBar(c, v);
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

}  // namespace

PlotAxes ChoosePlotAxes(const io::Trajectory& gt) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (const auto& s : gt.samples) {
    lo = lo.cwiseMin(s.t_world_camera);
    hi = hi.cwiseMax(s.t_world_camera);
  }
  const Eigen::Vector3d extent =
      gt.samples.empty() ? Eigen::Vector3d::Zero().eval() : Eigen::Vector3d(hi - lo);
  int dropped = 2;  // the axis of least extent; z on ties (a flat x-y trajectory)
  for (int a = 1; a >= 0; --a)
    if (extent[a] < extent[dropped]) dropped = a;
  PlotAxes axes;
  axes.horizontal = dropped == 0 ? 1 : 0;
  axes.vertical = dropped == 2 ? 1 : 2;
  return axes;
}

std::string TrajectoryPlotSvg(const io::Trajectory& gt, const io::Trajectory& est,
                              const TrajectoryMetrics& metrics) {
  SvgCanvas canvas;
  DrawPlot(canvas, gt, est, metrics);
  return canvas.Finish();
}

void WriteTrajectoryPlot(const io::Trajectory& gt, const io::Trajectory& est,
                         const TrajectoryMetrics& metrics, const std::string& path) {
  if (EndsWith(path, ".svg")) {
    io::WriteFileAtomically(path, TrajectoryPlotSvg(gt, est, metrics));
    return;
  }
  if (!EndsWith(path, ".png")) throw io::InputError(path, "plot file must end in .png or .svg");
  plot::CvCanvas canvas(kWidth, kHeight);
  DrawPlot(canvas, gt, est, metrics);
  io::WriteFileAtomically(path, canvas.EncodePng(path));
}

}  // namespace strux::eval
