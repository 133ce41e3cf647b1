/// \file plot_canvas.cpp
/// CvCanvas and NiceStep.
#include "eval/plot_canvas.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "io/errors.hpp"
#include "io/png_encode.hpp"

namespace strux::eval::plot {
namespace {

constexpr int kShift = 4;  // sub-pixel bits of the drawing coordinates
// Hershey simplex at scale 1 is about 30 px from the top of capitals to below descenders.
double Scale(double size) { return size / 30.0; }
// Text of 18 px and more gets a thicker stroke, so that titles read as titles.
int Thickness(double size) { return size >= 18.0 ? 2 : 1; }
cv::Point Pt(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * (1 << kShift))),
          static_cast<int>(std::lround(p.y() * (1 << kShift)))};
}
cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

}  // namespace

CvCanvas::CvCanvas(int width, int height)
    : image_(height, width, CV_8UC3, cv::Scalar(255, 255, 255)) {}

void CvCanvas::Polyline(const std::vector<Eigen::Vector2d>& px, Rgb c, double width) {
  std::vector<cv::Point> pts;
  for (const auto& p : px) pts.push_back(Pt(p));
  cv::polylines(image_, pts, false, Bgr(c), std::max(1, static_cast<int>(std::lround(width))),
                cv::LINE_AA, kShift);
}

void CvCanvas::Circle(const Eigen::Vector2d& px, double radius, Rgb c) {
  cv::circle(image_, Pt(px), static_cast<int>(radius * (1 << kShift)), Bgr(c), cv::FILLED,
             cv::LINE_AA, kShift);
}

void CvCanvas::Text(const Eigen::Vector2d& px, const std::string& s, double size, Rgb c,
                    Anchor anchor) {
  double x = px.x();
  if (anchor == Anchor::kMiddle) x -= TextWidth(s, size) / 2.0;
  if (anchor == Anchor::kEnd) x -= TextWidth(s, size);
  cv::putText(image_, s,
              cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(px.y()))),
              cv::FONT_HERSHEY_SIMPLEX, Scale(size), Bgr(c), Thickness(size), cv::LINE_AA);
}

double CvCanvas::TextWidth(const std::string& s, double size) const {
  int baseline = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, Scale(size), Thickness(size), &baseline)
      .width;
}

void CvCanvas::FillRect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c) {
  const cv::Point p(static_cast<int>(std::lround(std::min(a.x(), b.x()))),
                    static_cast<int>(std::lround(std::min(a.y(), b.y()))));
  const cv::Point q(static_cast<int>(std::lround(std::max(a.x(), b.x()))),
                    static_cast<int>(std::lround(std::max(a.y(), b.y()))));
  cv::rectangle(image_, p, q, Bgr(c), cv::FILLED);
}

std::string CvCanvas::EncodePng(const std::string& path) const {
  try {
    return io::EncodePng(image_);  // libpng, not cv::imencode (io/png_encode.hpp)
  } catch (const std::exception& e) {
    throw io::InputError(path, std::string("cannot encode PNG: ") + e.what());
  }
}

double NiceStep(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= v) return m * p;
  return p;
}

}  // namespace strux::eval::plot
