/// Tests of io/overlay.hpp on frames built in code: the class colour blended over a known
/// component's pixels, the rejected plane's magenta outline, the legend, the contact sheet's
/// grid, and the sink's files.
#include "io/overlay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "strux/scene_graph/scene_graph.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

using semantics::SemanticClass;
constexpr int kWidth = 320, kHeight = 240;
constexpr uint8_t kGrey = 100;

/// Row-major indices of the rectangle [u0, u1) x [v0, v1) at the frame's size.
std::vector<int32_t> RectPixels(int u0, int v0, int u1, int v1) {
  std::vector<int32_t> px;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) px.push_back(v * kWidth + u);
  return px;
}

/// A grey frame with a wall on [180, 300) x [120, 230), a floor on [20, 150) x [150, 230) and a
/// rejected plane on [200, 300) x [20, 90).
struct Fixture {
  RgbdFrame frame;
  pipeline::FrameResult result;
  Fixture() {
    frame.color = ColorImage(kWidth, kHeight, 3, kGrey);
    result.frame_index = 7;
    result.width = kWidth;
    result.height = kHeight;
    for (const auto& px : {RectPixels(180, 120, 300, 230), RectPixels(20, 150, 150, 230),
                           RectPixels(200, 20, 300, 90)}) {
      DetectedPlane p;
      p.inlier_pixels = px;
      result.planes.push_back(p);
    }
    const SemanticClass labels[2] = {SemanticClass::kWall, SemanticClass::kFloor};
    for (int i = 0; i < 2; ++i) {
      components::Component c;
      c.label = labels[i];
      c.plane_index = i;
      c.plane_indices = {i};
      result.components.push_back(c);
    }
    components::RejectedPlane r;
    r.plane_index = 2;
    r.reason = components::RejectReason::kAboveFloor;
    result.rejected.push_back(r);
  }
};

/// The pixel (u, v) of an RGB image.
scene_graph::Rgb At(const ColorImage& img, int u, int v) {
  const size_t i = 3 * (static_cast<size_t>(v) * img.width + u);
  return {img.data[i], img.data[i + 1], img.data[i + 2]};
}

/// The blend of the background grey with `c` at weight `alpha`.
scene_graph::Rgb Blend(scene_graph::Rgb c, double alpha) {
  auto mix = [&](uint8_t x) {
    return static_cast<uint8_t>(std::lround((1 - alpha) * kGrey + alpha * x));
  };
  return {mix(c.r), mix(c.g), mix(c.b)};
}

bool Near(scene_graph::Rgb a, scene_graph::Rgb b, int tol = 2) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

TEST(Overlay, FillsComponentsInTheirClassColour) {
  const Fixture f;
  OverlayConfig cfg;
  const ColorImage img = RenderOverlay(f.frame, f.result, cfg);
  ASSERT_EQ(img.width, kWidth);
  ASSERT_EQ(img.height, kHeight);
  // Inside each component, away from its outline and its centred label.
  const auto wall = Blend(scene_graph::ClassColor(SemanticClass::kWall), cfg.fill_alpha);
  const auto floor = Blend(scene_graph::ClassColor(SemanticClass::kFloor), cfg.fill_alpha);
  EXPECT_TRUE(Near(At(img, 190, 220), wall));
  EXPECT_TRUE(Near(At(img, 290, 130), wall));
  EXPECT_TRUE(Near(At(img, 30, 220), floor));
  // Outside everything (and below the legend) the colour image is unchanged.
  EXPECT_TRUE(Near(At(img, 165, 120), {kGrey, kGrey, kGrey}, 0));
  EXPECT_TRUE(Near(At(img, 210, 82), {kGrey, kGrey, kGrey}, 0));  // inside the rejected plane
}

TEST(Overlay, OutlinesRejectedPlanesAndDrawsTheLegend) {
  const Fixture f;
  const ColorImage img = RenderOverlay(f.frame, f.result);
  // The rejected plane's border is magenta (200 R, 60 G, 230 B; anti-aliased: allow a margin).
  int magenta = 0;
  for (int v = 15; v < 95; ++v)
    for (int u = 195; u < 305; ++u) {
      const auto p = At(img, u, v);
      magenta += p.r > 170 && p.g < 100 && p.b > 190;
    }
  EXPECT_GT(magenta, 2 * (100 + 70));  // most of the 2-px outline's perimeter
  // The legend box (dark) with white text at the top left.
  int dark = 0, white = 0;
  for (int v = 8; v < 90; ++v)
    for (int u = 8; u < 200; ++u) {
      const auto p = At(img, u, v);
      dark += p.r < 40 && p.g < 40 && p.b < 40;
      white += p.r > 200 && p.g > 200 && p.b > 200;
    }
  EXPECT_GT(dark, 5000);
  EXPECT_GT(white, 200);
}

TEST(Overlay, StridedInliersFillTheirBlocks) {
  Fixture f;
  f.result.inlier_stride_px = 4;
  // Keep only every 4th pixel of the wall's inliers (as the detector samples them).
  std::vector<int32_t> sparse;
  for (const int32_t p : f.result.planes[0].inlier_pixels)
    if ((p % kWidth) % 4 == 0 && (p / kWidth) % 4 == 0) sparse.push_back(p);
  f.result.planes[0].inlier_pixels = sparse;
  const ColorImage img = RenderOverlay(f.frame, f.result);
  const auto wall =
      Blend(scene_graph::ClassColor(SemanticClass::kWall), OverlayConfig{}.fill_alpha);
  EXPECT_TRUE(Near(At(img, 191, 221), wall));  // not an inlier itself, inside a block
}

TEST(Overlay, WithoutColourDrawsOnTheDepth) {
  Fixture f;
  f.frame.color = ColorImage();
  f.frame.depth.raw = Image<uint16_t>(kWidth, kHeight, 1, 2000);
  f.frame.depth.depth_scale = 1000.0;
  const ColorImage img = RenderOverlay(f.frame, f.result);
  EXPECT_EQ(img.width, kWidth);
  const auto p = At(img, 165, 120);
  EXPECT_EQ(p.r, p.g);
  EXPECT_GT(p.r, 150);  // 2 m is light grey
}

TEST(Overlay, RejectsAResultWithoutSize) {
  Fixture f;
  f.result.width = 0;
  EXPECT_THROW(RenderOverlay(f.frame, f.result), std::invalid_argument);
}

TEST(ContactSheet, SampleIsEvenlySpacedWithEnds) {
  std::vector<size_t> sel;
  for (size_t i = 0; i < 100; ++i) sel.push_back(10 + 3 * i);
  const std::vector<size_t> s = ContactSample(sel, 16);
  ASSERT_EQ(s.size(), 16u);
  EXPECT_EQ(s.front(), sel.front());
  EXPECT_EQ(s.back(), sel.back());
  for (size_t k = 1; k < s.size(); ++k) {
    EXPECT_GT(s[k], s[k - 1]);
    EXPECT_LE(s[k] - s[k - 1], 3u * 7u);  // gaps of 6 or 7 selected frames
  }
  EXPECT_EQ(ContactSample({4, 5}, 16), (std::vector<size_t>{4, 5}));
}

TEST(ContactSheet, GridOfThumbnailsWithCaptions) {
  OverlayConfig cfg;
  cfg.thumbnail_width_px = 160;
  cfg.contact_columns = 2;
  std::vector<std::pair<size_t, ColorImage>> thumbs;
  const uint8_t shades[3] = {30, 120, 220};
  for (int k = 0; k < 3; ++k) thumbs.emplace_back(k * 10, ColorImage(320, 240, 3, shades[k]));
  const ColorImage sheet = ContactSheet(thumbs, "test", cfg);
  // 2 columns x 2 rows of 160 x 120 thumbnails, 8 px gaps, 36 px title, 26 px captions.
  EXPECT_EQ(sheet.width, 8 + 2 * (160 + 8));
  EXPECT_EQ(sheet.height, 36 + 2 * (120 + 26 + 8) + 8);
  // The centre of each thumbnail has its shade, in grid order.
  const int cx[3] = {8 + 80, 8 + 168 + 80, 8 + 80};
  const int cy[3] = {36 + 60, 36 + 60, 36 + 154 + 60};
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(Near(At(sheet, cx[k], cy[k]), {shades[k], shades[k], shades[k]}, 1)) << k;
  // Caption text (dark) under the first thumbnail.
  int dark = 0;
  for (int v = 36 + 120; v < 36 + 120 + 26; ++v)
    for (int u = 8; u < 168; ++u) dark += At(sheet, u, v).r < 100;
  EXPECT_GT(dark, 50);
  EXPECT_THROW(ContactSheet({}, "x", cfg), std::invalid_argument);
}

TEST(OverlaySink, WritesOverlaysAndAContactSheetOfTheSample) {
  const testing::TempDir tmp("overlay");
  Fixture f;
  OverlaySink sink(tmp.str(), true, {7, 9});
  for (const size_t index : {7, 8, 9}) {
    f.result.frame_index = index;
    sink.OnResult(f.frame, f.result);
  }
  EXPECT_EQ(sink.overlays_written(), 3u);
  for (const size_t index : {7, 8, 9}) {
    const cv::Mat png = cv::imread(OverlayPath(tmp.str(), index), cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << index;
    EXPECT_EQ(png.cols, kWidth);
    EXPECT_EQ(png.rows, kHeight);
    const cv::Vec3b bgr = png.at<cv::Vec3b>(220, 190);  // the wall
    const auto want = Blend(scene_graph::ClassColor(SemanticClass::kWall), 0.5);
    EXPECT_TRUE(Near({bgr[2], bgr[1], bgr[0]}, want)) << index;
  }
  const auto path = sink.WriteContactSheet("test");
  ASSERT_TRUE(path.has_value());
  const cv::Mat sheet = cv::imread(*path, cv::IMREAD_COLOR);
  ASSERT_FALSE(sheet.empty());
  // Two sampled frames: one row of two 320-px thumbnails.
  EXPECT_EQ(sheet.cols, 8 + 2 * (320 + 8));
  EXPECT_EQ(sheet.rows, 36 + 240 + 26 + 8 + 8);
}

TEST(OverlaySink, NoSampledFrameNoContactSheet) {
  const testing::TempDir tmp("overlay");
  const Fixture f;
  OverlaySink sink(tmp.str(), false, {3});
  sink.OnResult(f.frame, f.result);  // frame 7: not sampled, no overlays
  EXPECT_FALSE(sink.WriteContactSheet("x").has_value());
  EXPECT_FALSE(std::filesystem::exists(tmp.str() + "/overlay"));
  EXPECT_FALSE(std::filesystem::exists(tmp.str() + "/contact.png"));
}

}  // namespace
}  // namespace strux::io
