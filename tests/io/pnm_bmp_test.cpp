// strux's own PGM/PPM and BMP decoders (io/pnm_bmp.hpp) and JPEG writer agree with OpenCV's
// codecs (which the tests may still link) pixel for pixel on generated images, and refuse
// truncated, lying or unsupported files with errors naming the file.
#include "io/pnm_bmp.hpp"

#include <gtest/gtest.h>
#include <jpeglib.h>

#include <cstdint>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "io/image_io.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

using strux::testing::ExpectError;
using strux::testing::TempDir;
using Bytes = std::vector<uint8_t>;

Bytes Encode(const cv::Mat& m, const char* ext) {
  Bytes bytes;
  EXPECT_TRUE(cv::imencode(ext, m, bytes)) << ext;
  return bytes;
}

cv::Mat Random(int rows, int cols, int type, double hi = 256.0) {
  cv::Mat m(rows, cols, type);
  cv::theRNG().state = 1234;
  cv::randu(m, 0.0, hi);
  return m;
}

/// `bytes` read as strux's colour reader did through OpenCV: cv::imdecode(IMREAD_UNCHANGED),
/// 16-bit scaled by 1/257 (convertTo), then grey, BGR or BGRA to RGB.
std::vector<uint8_t> OpenCvRgb(const Bytes& bytes) {
  cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(m.empty());
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  const int code = m.channels() == 1   ? cv::COLOR_GRAY2RGB
                   : m.channels() == 3 ? cv::COLOR_BGR2RGB
                                       : cv::COLOR_BGRA2RGB;
  cv::Mat rgb;
  cv::cvtColor(m, rgb, code);
  return std::vector<uint8_t>(rgb.datastart, rgb.dataend);
}

/// OpenCV's IMREAD_UNCHANGED reading of a single-channel image, widened to 16 bits.
std::vector<uint16_t> OpenCvGray(const Bytes& bytes, int* depth) {
  const cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(m.channels(), 1);
  *depth = m.depth();
  cv::Mat m16;
  m.convertTo(m16, CV_16U);
  return std::vector<uint16_t>(m16.ptr<uint16_t>(0), m16.ptr<uint16_t>(0) + m16.total());
}

void Le(Bytes* b, size_t at, uint32_t v, int n) {
  for (int k = 0; k < n; ++k) (*b)[at + k] = static_cast<uint8_t>(v >> (8 * k));
}

/// A BMP with a 40-byte info header: `rgb` (width * rows * 3, top row first) at 24 or 32 bits,
/// or `indices` (width * rows) at 8 bits with `palette` (R, G, B triples). Rows are written
/// bottom-up unless `top_down` (a negative height).
Bytes MakeBmp(int width, int rows, int bpp, const std::vector<uint8_t>& pixels, bool top_down,
              const std::vector<uint8_t>& palette = {}) {
  const size_t colours = palette.size() / 3;
  const size_t stride = (static_cast<size_t>(width) * bpp + 31) / 32 * 4;
  const size_t offset = 54 + 4 * colours;
  Bytes b(offset + stride * rows, 0);
  b[0] = 'B';
  b[1] = 'M';
  Le(&b, 2, static_cast<uint32_t>(b.size()), 4);
  Le(&b, 10, static_cast<uint32_t>(offset), 4);
  Le(&b, 14, 40, 4);
  Le(&b, 18, static_cast<uint32_t>(width), 4);
  Le(&b, 22, static_cast<uint32_t>(top_down ? -rows : rows), 4);
  Le(&b, 26, 1, 2);
  Le(&b, 28, static_cast<uint32_t>(bpp), 2);
  Le(&b, 46, static_cast<uint32_t>(colours), 4);
  for (size_t i = 0; i < colours; ++i) {
    b[54 + 4 * i] = palette[3 * i + 2];
    b[55 + 4 * i] = palette[3 * i + 1];
    b[56 + 4 * i] = palette[3 * i];
  }
  for (int v = 0; v < rows; ++v) {
    uint8_t* dst = b.data() + offset + stride * (top_down ? v : rows - 1 - v);
    for (int u = 0; u < width; ++u) {
      const size_t p = static_cast<size_t>(v) * width + u;
      if (bpp == 8) {
        dst[u] = pixels[p];
      } else {
        uint8_t* px = dst + u * (bpp / 8);
        px[0] = pixels[3 * p + 2];
        px[1] = pixels[3 * p + 1];
        px[2] = pixels[3 * p];
        if (bpp == 32) px[3] = 0x5a;  // Unused byte: must be ignored.
      }
    }
  }
  return b;
}

std::vector<uint8_t> Pattern(size_t n, int seed) {
  std::vector<uint8_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<uint8_t>((i * 37 + seed * 11 + i / 7) & 0xFF);
  return p;
}

// --- PGM / PPM

TEST(PnmDecoding, EightAndSixteenBitPgmMatchOpenCv) {
  for (const int type : {CV_8UC1, CV_16UC1}) {
    const cv::Mat m = Random(13, 17, type, type == CV_8UC1 ? 256.0 : 65536.0);
    const Bytes pgm = Encode(m, ".pgm");
    ASSERT_EQ(pgm[1], '5');  // OpenCV writes binary PGM.
    int depth = 0;
    const std::vector<uint16_t> ref = OpenCvGray(pgm, &depth);
    const GrayImage g = DecodeGrayImage(pgm.data(), pgm.size(), "g.pgm", "label image");
    EXPECT_EQ(g.bit_depth, depth == CV_16U ? 16 : 8);
    ASSERT_EQ(g.values.width, 17);
    ASSERT_EQ(g.values.height, 13);
    EXPECT_EQ(g.values.data, ref);
    // Colour reading of grey: replicated, 16-bit scaled to 8 bits (round(v / 257)).
    const ColorImage c = DecodeColorImage(pgm.data(), pgm.size(), "g.pgm");
    EXPECT_EQ(c.data, OpenCvRgb(pgm)) << "type " << type;
  }
}

TEST(PnmDecoding, SixteenBitPgmIsBigEndianAsTheNetpbmSpecSays) {
  const std::string text = "P5\n# a comment\n2 1\n65535\n";
  Bytes pgm(text.begin(), text.end());
  for (const uint8_t b : {0x01, 0x02, 0xAB, 0xCD}) pgm.push_back(b);
  const DepthImage d = DecodeDepthImage(pgm.data(), pgm.size(), "be.pgm", 1000.0);
  ASSERT_EQ(d.width(), 2);
  EXPECT_EQ(d.raw.at(0, 0), 0x0102);
  EXPECT_EQ(d.raw.at(1, 0), 0xABCD);
  int depth = 0;
  EXPECT_EQ(d.raw.data, OpenCvGray(pgm, &depth));
}

TEST(PnmDecoding, PpmMatchesOpenCvAndKeepsSamplesBelowMaxval) {
  for (const int type : {CV_8UC3, CV_16UC3}) {
    const cv::Mat m = Random(9, 11, type, type == CV_8UC3 ? 256.0 : 65536.0);
    const Bytes ppm = Encode(m, ".ppm");
    ASSERT_EQ(ppm[1], '6');
    const ColorImage c = DecodeColorImage(ppm.data(), ppm.size(), "c.ppm");
    ASSERT_EQ(c.width, 11);
    EXPECT_EQ(c.data, OpenCvRgb(ppm)) << "type " << type;
  }
  // maxval 100: samples are kept as stored (not stretched to 255), as OpenCV does.
  const std::string text = "P6 2 1 100\n";
  Bytes ppm(text.begin(), text.end());
  for (const uint8_t b : {10, 20, 30, 100, 50, 0}) ppm.push_back(b);
  const ColorImage c = DecodeColorImage(ppm.data(), ppm.size(), "m.ppm");
  EXPECT_EQ(c.data, (std::vector<uint8_t>{10, 20, 30, 100, 50, 0}));
  EXPECT_EQ(c.data, OpenCvRgb(ppm));
  // A PPM is no depth or label image.
  ExpectError<BadFrameError>([&] { DecodeDepthImage(ppm.data(), ppm.size(), "m.ppm", 1000.0); },
                             "m.ppm", {"16-bit single-channel", "8-bit 3-channel"});
  ExpectError<BadFrameError>([&] { DecodeLabelImage(ppm.data(), ppm.size(), "m.ppm"); }, "m.ppm",
                             {"single-channel", "8-bit 3-channel"});
}

TEST(PnmDecoding, TruncatedLyingAndAsciiFilesAreRefused) {
  const Bytes pgm = Encode(Random(8, 8, CV_16UC1, 65536.0), ".pgm");
  const Bytes cut(pgm.begin(), pgm.end() - 1);
  ExpectError<BadFrameError>([&] { DecodeDepthImage(cut.data(), cut.size(), "cut.pgm", 1000.0); },
                             "cut.pgm", {"truncated", "8x8"});
  EXPECT_THROW(DecodePnm(cut.data(), cut.size(), "cut.pgm"), BadFrameError);
  // A header claiming 65536x65536 fails on the limit, before the payload is looked at.
  const std::string big = "P5 65536 65536 255\nxyz";
  const Bytes lying(big.begin(), big.end());
  ExpectError<BadFrameError>([&] { DecodeLabelImage(lying.data(), lying.size(), "big.pgm"); },
                             "big.pgm", {"65536x65536", "more than the limit"});
  // Within the limit, the missing pixels are found before anything is allocated.
  const std::string small = "P5 4000 4000 255\nxyz";
  const Bytes lie(small.begin(), small.end());
  ExpectError<BadFrameError>([&] { DecodeLabelImage(lie.data(), lie.size(), "lie.pgm"); },
                             "lie.pgm", {"truncated", "4000x4000"});
  const std::string ascii = "P2 2 1 255\n1 2\n";
  const Bytes p2(ascii.begin(), ascii.end());
  ExpectError<BadFrameError>([&] { DecodeLabelImage(p2.data(), p2.size(), "a.pgm"); }, "a.pgm",
                             {"ASCII", "P2", "expected binary P5"});
}

// --- BMP

TEST(BmpDecoding, OpenCvsOwnBmpsDecodeTheSame) {
  // OpenCV writes 24-bit colour and 8-bit grey-palette BMPs, bottom-up; odd widths pad rows.
  const cv::Mat bgr = Random(7, 9, CV_8UC3);
  const Bytes b24 = Encode(bgr, ".bmp");
  const ColorImage c = DecodeColorImage(b24.data(), b24.size(), "c.bmp");
  ASSERT_EQ(c.width, 9);
  ASSERT_EQ(c.height, 7);
  EXPECT_EQ(c.data, OpenCvRgb(b24));
  const Bytes b8 = Encode(Random(5, 11, CV_8UC1), ".bmp");
  int depth = 0;
  const GrayImage g = DecodeGrayImage(b8.data(), b8.size(), "g.bmp", "label image");
  EXPECT_EQ(g.bit_depth, 8);
  EXPECT_EQ(g.values.data, OpenCvGray(b8, &depth));
  EXPECT_EQ(depth, CV_8U);
  EXPECT_EQ(DecodeColorImage(b8.data(), b8.size(), "g.bmp").data, OpenCvRgb(b8));
}

TEST(BmpDecoding, TwentyFourAndThirtyTwoBitBottomUpAndTopDownMatchOpenCv) {
  const int w = 5, h = 4;
  const std::vector<uint8_t> rgb = Pattern(static_cast<size_t>(w) * h * 3, 1);
  for (const int bpp : {24, 32}) {
    for (const bool top_down : {false, true}) {
      const Bytes bmp = MakeBmp(w, h, bpp, rgb, top_down);
      EXPECT_EQ(BmpHeaderSize(bmp.data(), bmp.size()), std::make_pair(w, h));
      const ColorImage c = DecodeColorImage(bmp.data(), bmp.size(), "x.bmp");
      EXPECT_EQ(c.data, rgb) << bpp << " bits, top_down " << top_down;
      EXPECT_EQ(c.data, OpenCvRgb(bmp)) << bpp << " bits, top_down " << top_down;
    }
  }
}

TEST(BmpDecoding, EightBitPalettesGreyAndColour) {
  const int w = 6, h = 3;
  const std::vector<uint8_t> indices = Pattern(static_cast<size_t>(w) * h, 2);
  std::vector<uint8_t> grey_palette, colour_palette;
  for (int i = 0; i < 256; ++i) {
    const uint8_t g = static_cast<uint8_t>(255 - i);  // Not the identity: values come from it.
    grey_palette.insert(grey_palette.end(), {g, g, g});
    colour_palette.insert(colour_palette.end(), {static_cast<uint8_t>(i), g, 7});
  }
  for (const bool top_down : {false, true}) {
    const Bytes grey = MakeBmp(w, h, 8, indices, top_down, grey_palette);
    int depth = 0;
    const GrayImage g = DecodeGrayImage(grey.data(), grey.size(), "g.bmp", "label image");
    EXPECT_EQ(g.values.data, OpenCvGray(grey, &depth));
    EXPECT_EQ(g.values.at(0, 0), 255 - indices[0]);
    EXPECT_EQ(DecodeColorImage(grey.data(), grey.size(), "g.bmp").data, OpenCvRgb(grey));
    const Bytes colour = MakeBmp(w, h, 8, indices, top_down, colour_palette);
    EXPECT_EQ(DecodeColorImage(colour.data(), colour.size(), "p.bmp").data, OpenCvRgb(colour));
    ExpectError<BadFrameError>([&] { DecodeLabelImage(colour.data(), colour.size(), "p.bmp"); },
                               "p.bmp", {"single-channel", "8-bit 3-channel"});
  }
  // A short palette: the indices past it are black, as in OpenCV.
  const std::vector<uint8_t> short_palette(3 * 16, 200);
  const Bytes few = MakeBmp(w, h, 8, indices, false, short_palette);
  EXPECT_EQ(DecodeColorImage(few.data(), few.size(), "f.bmp").data, OpenCvRgb(few));
}

TEST(BmpDecoding, UnsupportedTruncatedAndLyingFilesNameTheFile) {
  const std::vector<uint8_t> rgb = Pattern(4 * 4 * 3, 3);
  Bytes rle = MakeBmp(4, 4, 24, rgb, false);
  Le(&rle, 30, 1, 4);  // BI_RLE8
  ExpectError<BadFrameError>([&] { DecodeColorImage(rle.data(), rle.size(), "rle.bmp"); },
                             "rle.bmp", {"compression 1", "RLE8", "expected uncompressed BI_RGB"});
  Bytes b16 = MakeBmp(4, 4, 24, rgb, false);
  Le(&b16, 28, 16, 2);
  ExpectError<BadFrameError>([&] { DecodeColorImage(b16.data(), b16.size(), "16.bmp"); }, "16.bmp",
                             {"16 bits per pixel", "expected 8 (with a palette), 24"});
  Bytes os2 = MakeBmp(4, 4, 24, rgb, false);
  Le(&os2, 14, 12, 4);
  ExpectError<BadFrameError>([&] { DecodeColorImage(os2.data(), os2.size(), "os2.bmp"); },
                             "os2.bmp", {"info header of 12 bytes", "expected BITMAPINFOHEADER"});
  const Bytes full = MakeBmp(4, 4, 24, rgb, false);
  const Bytes cut(full.begin(), full.end() - 5);
  ExpectError<BadFrameError>([&] { DecodeColorImage(cut.data(), cut.size(), "cut.bmp"); },
                             "cut.bmp", {"truncated", "4x4"});
  Bytes big = full;
  Le(&big, 18, 60000, 4);
  Le(&big, 22, 60000, 4);
  ExpectError<BadFrameError>([&] { DecodeColorImage(big.data(), big.size(), "big.bmp"); },
                             "big.bmp", {"60000x60000", "more than the limit"});
  Bytes lie = full;
  Le(&lie, 18, 3000, 4);
  Le(&lie, 22, static_cast<uint32_t>(-3000), 4);
  ExpectError<BadFrameError>([&] { DecodeColorImage(lie.data(), lie.size(), "lie.bmp"); },
                             "lie.bmp", {"truncated", "3000x3000"});
}

// --- JPEG

TEST(JpegDecoding, GreyJpegLabelsAndCmykColourMatchOpenCv) {
  cv::Mat grey(16, 24, CV_8UC1);
  for (int v = 0; v < grey.rows; ++v)
    for (int u = 0; u < grey.cols; ++u) grey.at<uint8_t>(v, u) = static_cast<uint8_t>(8 * u + v);
  const Bytes jpg = Encode(grey, ".jpg");
  int depth = 0;
  const GrayImage g = DecodeGrayImage(jpg.data(), jpg.size(), "g.jpg", "label image");
  EXPECT_EQ(g.values.data, OpenCvGray(jpg, &depth));

  // A CMYK JPEG written with libjpeg directly (OpenCV cannot write one).
  const int w = 8, h = 8;
  std::vector<uint8_t> cmyk(static_cast<size_t>(w) * h * 4);
  for (size_t i = 0; i < cmyk.size(); ++i) cmyk[i] = static_cast<uint8_t>(40 + (i * 13) % 200);
  jpeg_compress_struct cinfo{};
  jpeg_error_mgr err;
  cinfo.err = jpeg_std_error(&err);
  jpeg_create_compress(&cinfo);
  unsigned char* buf = nullptr;
  unsigned long len = 0;
  jpeg_mem_dest(&cinfo, &buf, &len);
  cinfo.image_width = w;
  cinfo.image_height = h;
  cinfo.input_components = 4;
  cinfo.in_color_space = JCS_CMYK;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, 95, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  for (int v = 0; v < h; ++v) {
    JSAMPROW row = cmyk.data() + static_cast<size_t>(v) * w * 4;
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  const Bytes cmyk_jpg(buf, buf + len);
  std::free(buf);
  const ColorImage c = DecodeColorImage(cmyk_jpg.data(), cmyk_jpg.size(), "cmyk.jpg");
  EXPECT_EQ(c.data, OpenCvRgb(cmyk_jpg));
}

TEST(JpegWriting, RoundTripsWithinTheQualityTolerance) {
  const TempDir dir("jpeg");
  ColorImage smooth(48, 32, 3);
  for (int v = 0; v < smooth.height; ++v) {
    for (int u = 0; u < smooth.width; ++u) {
      const size_t p = 3 * (static_cast<size_t>(v) * smooth.width + u);
      smooth.data[p] = static_cast<uint8_t>(5 * u);
      smooth.data[p + 1] = static_cast<uint8_t>(7 * v);
      smooth.data[p + 2] = static_cast<uint8_t>(128 + u - v);
    }
  }
  for (const char* name : {"a.jpg", "b.JPEG"}) {
    const std::string path = dir.str() + "/" + name;
    WriteColorImage(path, smooth);
    const ColorImage back = ReadColorImage(path);
    ASSERT_EQ(back.width, smooth.width);
    ASSERT_EQ(back.height, smooth.height);
    int worst = 0;
    for (size_t i = 0; i < back.data.size(); ++i)
      worst = std::max(worst, std::abs(back.data[i] - smooth.data[i]));
    EXPECT_LE(worst, 8) << name;  // Quality 95 on a smooth ramp: a few levels at most.
    EXPECT_GT(worst, 0) << name << ": written lossless? then it is not a JPEG";
    // The same pixels as OpenCV's own JPEG of the image at its default quality (95).
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(smooth.height, smooth.width, CV_8UC3, smooth.data.data()), bgr,
                 cv::COLOR_RGB2BGR);
    EXPECT_EQ(back.data, OpenCvRgb(Encode(bgr, ".jpg"))) << name;
  }
  ExpectError<InputError>([&] { WriteColorImage(dir.str() + "/c.bmp", smooth); },
                          dir.str() + "/c.bmp", {"'.bmp'", "expected .png, .jpg or .jpeg"});
}

}  // namespace
}  // namespace strux::io
