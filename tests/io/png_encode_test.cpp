// EncodePng (libpng) against the project's decoders and OpenCV's: the bytes it writes decode to
// the same pixels, for 16-bit grey (masks, depth), RGB and BGR rows, with padded strides.
#include "io/png_encode.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "io/image_io.hpp"

namespace strux::io {
namespace {

const uint8_t* Bytes(const std::string& s) { return reinterpret_cast<const uint8_t*>(s.data()); }

TEST(PngEncode, SixteenBitGreyRoundTripsThroughTheLabelDecoder) {
  const int w = 7, h = 5;
  std::vector<uint16_t> px(w * h);
  for (int i = 0; i < w * h; ++i) px[i] = static_cast<uint16_t>(i * 997 + 3);  // high bytes too
  PngLayout l;
  l.width = w;
  l.height = h;
  l.bit_depth = 16;
  const std::string png = EncodePng(px.data(), l);
  const Image<uint16_t> back = DecodeLabelImage(Bytes(png), png.size(), "mem.png");
  ASSERT_EQ(back.width, w);
  ASSERT_EQ(back.height, h);
  for (int i = 0; i < w * h; ++i) EXPECT_EQ(back.data[i], px[i]) << i;
}

TEST(PngEncode, RgbRowsWithPaddingDecodeToTheSameColours) {
  const int w = 3, h = 2, stride = 16;  // 9 bytes of pixels, 7 of padding per row
  std::vector<uint8_t> rows(stride * h, 0xEE);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      for (int c = 0; c < 3; ++c)
        rows[v * stride + u * 3 + c] = static_cast<uint8_t>(40 * u + 10 * v + c);
  PngLayout l;
  l.width = w;
  l.height = h;
  l.channels = 3;
  l.row_stride_bytes = stride;
  const std::string png = EncodePng(rows.data(), l);
  const ColorImage rgb = DecodeColorImage(Bytes(png), png.size(), "mem.png");
  ASSERT_EQ(rgb.width, w);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(rgb.data[(v * w + u) * 3 + c], rows[v * stride + u * 3 + c]);
}

TEST(PngEncode, OpenCvBgrMatsKeepTheirChannelOrder) {
  cv::Mat bgr(4, 6, CV_8UC3, cv::Scalar(200, 100, 50));  // B, G, R
  const std::string png = EncodePng(bgr);
  const cv::Mat back = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(back.at<cv::Vec3b>(2, 3), cv::Vec3b(200, 100, 50));
}

TEST(PngEncode, RejectsLayoutsItCannotWrite) {
  uint8_t px[4] = {};
  PngLayout l;
  l.width = 2;
  l.height = 2;
  l.channels = 2;
  EXPECT_THROW(EncodePng(px, l), std::invalid_argument);
  l.channels = 1;
  l.bit_depth = 12;
  EXPECT_THROW(EncodePng(px, l), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat(2, 2, CV_32FC1)), std::invalid_argument);
}

}  // namespace
}  // namespace strux::io
