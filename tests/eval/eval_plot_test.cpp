/// Tests of eval/eval_plot.hpp on results built in code: picture sizes, bar heights that follow
/// the metrics, and the found / missed / false-positive colours where each frame's counts put
/// them.
#include "eval/eval_plot.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "tests/io/fixtures.hpp"

namespace strux::eval {
namespace {

cv::Mat Decode(const std::string& png) {
  return cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
}

bool Is(const cv::Mat& img, int x, int y, plot::Rgb c) {
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return p[2] == c.r && p[1] == c.g && p[0] == c.b;
}

/// Pixels of colour `c` in column `x`.
int ColumnCount(const cv::Mat& img, int x, plot::Rgb c) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y) n += Is(img, x, y, c);
  return n;
}

Counts Make(long tp, long fn, long fp) {
  Counts k;
  k.tp = k.tp_det = tp;
  k.fn = fn;
  k.fp = fp;
  k.visible = tp + fn;
  return k;
}

SequenceResult Sequence() {
  SequenceResult r;
  r.sequence = "apt";
  r.per_class["wall"] = Make(6, 2, 2);   // P 0.75, R 0.75
  r.per_class["floor"] = Make(4, 0, 0);  // P 1, R 1
  r.counts = Make(10, 2, 2);
  r.frames = 4;
  r.per_frame = {{0, Make(3, 0, 0)}, {5, Make(2, 1, 0)}, {10, Make(2, 1, 2)}, {15, Make(3, 0, 0)}};
  return r;
}

TEST(EvalPlot, ClassChartBarsFollowTheMetrics) {
  const cv::Mat img = Decode(ClassChartPng({Sequence()}, "per_class.png"));
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, kClassChartWidth);
  EXPECT_EQ(img.rows, kClassChartHeight);
  // Groups are centred at 80 + (g + 0.5) * 700 / 3; the precision bar is the first of three
  // 46-px bars, the F1 bar the third; bar height = value * 300 px.
  const double wall_x = 80 + 0.5 * 700 / 3.0, floor_x = 80 + 1.5 * 700 / 3.0;
  const int wall_p = ColumnCount(img, static_cast<int>(wall_x - 1.5 * 46 + 20), kPrecisionColor);
  const int floor_p = ColumnCount(img, static_cast<int>(floor_x - 1.5 * 46 + 20), kPrecisionColor);
  const int floor_f1 = ColumnCount(img, static_cast<int>(floor_x + 0.5 * 46 + 20), kF1Color);
  EXPECT_NEAR(wall_p, 0.75 * 300, 3);
  EXPECT_NEAR(floor_p, 300, 3);
  EXPECT_NEAR(floor_f1, 300, 3);
  EXPECT_THROW(ClassChartPng({}, "x.png"), std::invalid_argument);
}

TEST(EvalPlot, TimelineStacksFoundMissedAndFalsePositives) {
  const SequenceResult r = Sequence();
  const cv::Mat img = Decode(TimelinePng(r, "timeline.png"));
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, kTimelineWidth);
  EXPECT_EQ(img.rows, kTimelineHeight);
  // 4 frames over 1000 px: bars 250 px wide from x = 80; 3 units up, 2 down over 320 px.
  const double unit = 320.0 / 5.0;
  const auto centre = [](int i) { return 80 + 250 * i + 125; };
  EXPECT_NEAR(ColumnCount(img, centre(0), kFoundColor), 3 * unit, 3);
  EXPECT_EQ(ColumnCount(img, centre(0), kMissedColor), 0);
  EXPECT_NEAR(ColumnCount(img, centre(1), kFoundColor), 2 * unit, 3);
  EXPECT_NEAR(ColumnCount(img, centre(1), kMissedColor), 1 * unit, 3);
  EXPECT_NEAR(ColumnCount(img, centre(2), kFalsePositiveColor), 2 * unit, 3);
  // Found sits on the axis (y = 80 + 3 units), false positives below it.
  const int zero_y = static_cast<int>(80 + 3 * unit);
  EXPECT_TRUE(Is(img, centre(2), zero_y - 5, kFoundColor));
  EXPECT_TRUE(Is(img, centre(2), zero_y + 5, kFalsePositiveColor));
  SequenceResult empty = r;
  empty.per_frame.clear();
  EXPECT_THROW(TimelinePng(empty, "x.png"), std::invalid_argument);
}

TEST(EvalPlot, WritesOneTimelinePerSequence) {
  const testing::TempDir tmp("eval_plot");
  SequenceResult a = Sequence(), b = Sequence();
  b.sequence = "office";
  const auto one = WriteFramePlots({a}, tmp.str() + "/one");
  EXPECT_EQ(one.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(tmp.str() + "/one/timeline.png"));
  const auto two = WriteFramePlots({a, b}, tmp.str() + "/two");
  ASSERT_EQ(two.size(), 3u);
  for (const auto& p : two) EXPECT_GT(std::filesystem::file_size(p), 1000u) << p;
  EXPECT_TRUE(std::filesystem::exists(tmp.str() + "/two/timeline_office.png"));
}

}  // namespace
}  // namespace strux::eval
