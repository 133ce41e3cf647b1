#pragma once
/// \file plot_canvas.hpp
/// The drawing surface of eval's plots (trajectory_plot.cpp, eval_plot.cpp): a Canvas of lines,
/// circles, rectangles and text in pixels (y down), its OpenCV implementation that encodes PNG,
/// and the round tick step of an axis. Eval-internal.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace strux::eval::plot {

/// An 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

/// Horizontal anchor of a text.
enum class Anchor { kStart, kMiddle, kEnd };

/// The drawing operations of a plot, in pixels (y down); one implementation per format.
class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void Polyline(const std::vector<Eigen::Vector2d>& px, Rgb c, double width) = 0;
  virtual void Circle(const Eigen::Vector2d& px, double radius, Rgb c) = 0;
  /// Text with its baseline at px.y(); size is the font's em height in pixels.
  virtual void Text(const Eigen::Vector2d& px, const std::string& s, double size, Rgb c,
                    Anchor anchor) = 0;
  /// Width in pixels of `s` at font size `size`.
  virtual double TextWidth(const std::string& s, double size) const = 0;
  void Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c, double width) {
    Polyline({a, b}, c, width);
  }
};

/// A Canvas on a white OpenCV image of `width` x `height` pixels (Hershey simplex text,
/// anti-aliased lines), with filled rectangles for bar charts.
class CvCanvas : public Canvas {
 public:
  CvCanvas(int width, int height);
  void Polyline(const std::vector<Eigen::Vector2d>& px, Rgb c, double width) override;
  void Circle(const Eigen::Vector2d& px, double radius, Rgb c) override;
  void Text(const Eigen::Vector2d& px, const std::string& s, double size, Rgb c,
            Anchor anchor) override;
  double TextWidth(const std::string& s, double size) const override;
  /// A filled axis-aligned rectangle between corners `a` and `b`.
  void FillRect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c);
  /// The picture as PNG bytes; throws io::InputError naming `path` when encoding fails.
  std::string EncodePng(const std::string& path) const;
  const cv::Mat& image() const { return image_; }

 private:
  cv::Mat image_;
};

/// 1, 2 or 5 times a power of ten, the largest not above `v` (> 0).
double NiceStep(double v);

}  // namespace strux::eval::plot
