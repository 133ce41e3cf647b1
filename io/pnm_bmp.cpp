/// \file pnm_bmp.cpp
/// Binary PGM/PPM and uncompressed BMP decoding (io/pnm_bmp.hpp says why not cv::imdecode).
/// Every size is checked against the bytes actually in the file before anything is allocated.
#include "io/pnm_bmp.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>

#include "io/errors.hpp"

namespace strux::io {
namespace {

// ---------------------------------------------------------------------------------------------
// PGM/PPM

/// A parsed PGM/PPM header: `kind` is the magic's digit ('2', '3', '5' or '6').
struct PnmHeader {
  char kind = '5';
  int64_t width = 0;
  int64_t height = 0;
  int64_t maxval = 0;
  size_t payload = 0;  ///< Offset of the first pixel byte (after one whitespace byte).

  int channels() const { return kind == '3' || kind == '6' ? 3 : 1; }
  int bytes_per_sample() const { return maxval > 255 ? 2 : 1; }
  bool binary() const { return kind == '5' || kind == '6'; }
};

/// Stricter than OpenCV's reader on purpose: a header read differently by the size check and
/// the decoder could pass the check with one size and be decoded with another (fuzz_depth_png
/// found "4444#44445"); both now use this parse.
std::optional<PnmHeader> ParsePnmHeader(const uint8_t* h, size_t n) {
  if (n < 3 || h[0] != 'P' || (h[1] != '2' && h[1] != '3' && h[1] != '5' && h[1] != '6'))
    return std::nullopt;
  size_t i = 2;
  std::array<int64_t, 3> v{0, 0, 0};  // width, height, maxval
  for (auto& x : v) {
    if (i >= n || !std::isspace(h[i])) return std::nullopt;
    while (i < n && (std::isspace(h[i]) || h[i] == '#')) {
      if (h[i] == '#') {
        while (i < n && h[i] != '\n') ++i;
      } else {
        ++i;
      }
    }
    if (i >= n || !std::isdigit(h[i])) return std::nullopt;
    while (i < n && std::isdigit(h[i])) {
      x = x * 10 + (h[i++] - '0');
      if (x > 0x7fffffff) return std::nullopt;
    }
  }
  if (v[0] == 0 || v[1] == 0 || v[2] == 0 || v[2] > 65535 || i >= n || !std::isspace(h[i]))
    return std::nullopt;
  PnmHeader hdr;
  hdr.kind = static_cast<char>(h[1]);
  hdr.width = v[0];
  hdr.height = v[1];
  hdr.maxval = v[2];
  hdr.payload = i + 1;
  return hdr;
}

/// Whether the `n`-byte file holds every pixel byte `hdr` promises (no overflow: width and
/// height are < 2^31, and each pixel takes at least one byte).
bool PnmPayloadFits(const PnmHeader& hdr, size_t n) {
  const uint64_t available = n - hdr.payload;
  const uint64_t pixels = static_cast<uint64_t>(hdr.width) * static_cast<uint64_t>(hdr.height);
  const uint64_t bytes_per_pixel = static_cast<uint64_t>(hdr.channels() * hdr.bytes_per_sample());
  return pixels <= available / bytes_per_pixel;
}

// ---------------------------------------------------------------------------------------------
// BMP

uint16_t Le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t Le32(const uint8_t* p) {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

constexpr size_t kBmpFileHeaderBytes = 14;
constexpr uint32_t kBiRgb = 0, kBiBitfields = 3;

/// The BITMAPFILEHEADER and BITMAPINFOHEADER fields the decoder uses.
struct BmpHeader {
  uint32_t pixel_offset = 0;  ///< bfOffBits: where the pixel rows start.
  uint32_t info_bytes = 0;    ///< biSize: 40, or 52/56/108/124 for the V2..V5 headers.
  int64_t width = 0;
  int64_t height = 0;  ///< Negative: rows stored top-down.
  uint16_t bits_per_pixel = 0;
  uint32_t compression = 0;
  uint32_t colors_used = 0;
};

const char* CompressionName(uint32_t c) {
  switch (c) {
    case 1:
      return "RLE8";
    case 2:
      return "RLE4";
    case 3:
      return "BI_BITFIELDS";
    case 4:
      return "JPEG";
    case 5:
      return "PNG";
    default:
      return "unknown";
  }
}

/// Checks the header fields strux decodes; throws BadFrameError naming `name` otherwise.
BmpHeader ParseBmpHeader(const uint8_t* d, size_t n, const std::string& name) {
  constexpr size_t kMinBytes = kBmpFileHeaderBytes + 40;
  if (n < kMinBytes || d[0] != 'B' || d[1] != 'M') {
    throw BadFrameError(name, "invalid BMP header: expected \"BM\" and at least " +
                                  std::to_string(kMinBytes) + " bytes of headers, found " +
                                  std::to_string(n) + " bytes");
  }
  BmpHeader h;
  h.pixel_offset = Le32(d + 10);
  h.info_bytes = Le32(d + 14);
  h.width = static_cast<int32_t>(Le32(d + 18));
  h.height = static_cast<int32_t>(Le32(d + 22));
  h.bits_per_pixel = Le16(d + 28);
  h.compression = Le32(d + 30);
  h.colors_used = Le32(d + 46);
  const std::array<uint32_t, 5> known{40, 52, 56, 108, 124};
  if (std::find(known.begin(), known.end(), h.info_bytes) == known.end() ||
      kBmpFileHeaderBytes + h.info_bytes > n) {
    throw BadFrameError(name, "unsupported BMP info header of " + std::to_string(h.info_bytes) +
                                  " bytes: expected BITMAPINFOHEADER (40) or its V2-V5 "
                                  "extensions (52, 56, 108, 124) within the file");
  }
  if (h.width <= 0 || h.height == 0 || h.height == INT32_MIN) {
    throw BadFrameError(name, "invalid BMP size " + SizeText(h.width, h.height) +
                                  ": expected a positive width and a non-zero height");
  }
  if (h.bits_per_pixel != 8 && h.bits_per_pixel != 24 && h.bits_per_pixel != 32) {
    throw BadFrameError(name, "unsupported BMP of " + std::to_string(h.bits_per_pixel) +
                                  " bits per pixel: expected 8 (with a palette), 24 or 32");
  }
  return h;
}

/// Whether BI_BITFIELDS masks (after a 40-byte info header, or inside a longer one) are the
/// plain B, G, R byte order of a 32-bit BI_RGB image.
bool StandardBitfields(const uint8_t* d, size_t n, const BmpHeader& h) {
  const size_t at = kBmpFileHeaderBytes + 40;
  if (h.bits_per_pixel != 32 || at + 12 > n) return false;
  return Le32(d + at) == 0x00FF0000u && Le32(d + at + 4) == 0x0000FF00u &&
         Le32(d + at + 8) == 0x000000FFu;
}

void CheckBmpCompression(const uint8_t* d, size_t n, const BmpHeader& h, const std::string& name) {
  if (h.compression == kBiRgb) return;
  if (h.compression == kBiBitfields && StandardBitfields(d, n, h)) return;
  throw BadFrameError(name, "unsupported BMP compression " + std::to_string(h.compression) + " (" +
                                CompressionName(h.compression) +
                                "): expected uncompressed BI_RGB (0), or BI_BITFIELDS with the "
                                "standard 32-bit B, G, R masks");
}

/// The 8-bit image's palette as R, G, B triples (256 entries, unused ones black as in OpenCV).
std::array<std::array<uint8_t, 3>, 256> ReadPalette(const uint8_t* d, size_t n, const BmpHeader& h,
                                                    const std::string& name) {
  if (h.colors_used > 256) {
    throw BadFrameError(name, "BMP palette of " + std::to_string(h.colors_used) +
                                  " colours: expected at most 256 for 8 bits per pixel");
  }
  const size_t count = h.colors_used == 0 ? 256 : h.colors_used;
  const size_t at = kBmpFileHeaderBytes + h.info_bytes;
  if (at + 4 * count > n) {
    throw BadFrameError(
        name, "BMP palette of " + std::to_string(count) + " colours runs past the end of the file");
  }
  std::array<std::array<uint8_t, 3>, 256> palette{};
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* e = d + at + 4 * i;  // B, G, R, reserved
    palette[i] = {e[2], e[1], e[0]};
  }
  return palette;
}

}  // namespace

std::optional<std::pair<int, int>> PnmHeaderSize(const uint8_t* data, size_t size,
                                                 bool need_payload) {
  const auto hdr = ParsePnmHeader(data, size);
  if (!hdr) return std::nullopt;
  if (need_payload && hdr->binary() && !PnmPayloadFits(*hdr, size)) return std::nullopt;
  return std::make_pair(static_cast<int>(hdr->width), static_cast<int>(hdr->height));
}

std::optional<std::pair<int, int>> BmpHeaderSize(const uint8_t* h, size_t n) {
  if (n < 26 || h[0] != 'B' || h[1] != 'M') return std::nullopt;
  const int64_t w = static_cast<int32_t>(Le32(h + 18));
  const int64_t hgt = std::abs(int64_t{static_cast<int32_t>(Le32(h + 22))});
  if (w <= 0 || hgt <= 0 || hgt > 0x7fffffff) return std::nullopt;
  return std::make_pair(static_cast<int>(w), static_cast<int>(hgt));
}

StoredImage DecodePnm(const uint8_t* data, size_t size, const std::string& name) {
  const auto hdr = ParsePnmHeader(data, size);
  if (!hdr) {
    throw BadFrameError(name,
                        "invalid PGM/PPM header: expected P5 or P6, then width, height "
                        "and maxval (1..65535) as decimal numbers");
  }
  if (!hdr->binary()) {
    throw BadFrameError(name, std::string("ASCII PGM/PPM (P") + hdr->kind +
                                  ") is not supported: expected binary P5 (PGM) or P6 (PPM)");
  }
  if (!PnmPayloadFits(*hdr, size)) {
    throw BadFrameError(name, "image is truncated: its PGM/PPM header promises " +
                                  SizeText(hdr->width, hdr->height) +
                                  " pixels, the file holds fewer");
  }
  StoredImage img;
  img.width = static_cast<int>(hdr->width);
  img.height = static_cast<int>(hdr->height);
  img.channels = hdr->channels();
  img.bit_depth = 8 * hdr->bytes_per_sample();
  const size_t samples = static_cast<size_t>(img.width) * img.height * img.channels;
  const uint8_t* p = data + hdr->payload;
  if (img.bit_depth == 8) {
    img.samples8.assign(p, p + samples);
  } else {
    img.samples16.resize(samples);
    for (size_t i = 0; i < samples; ++i) {  // Netpbm stores 16-bit samples big-endian.
      img.samples16[i] = static_cast<uint16_t>((p[2 * i] << 8) | p[2 * i + 1]);
    }
  }
  return img;
}

StoredImage DecodeBmp(const uint8_t* data, size_t size, const std::string& name) {
  const BmpHeader h = ParseBmpHeader(data, size, name);
  CheckBmpCompression(data, size, h, name);
  const int64_t rows = std::abs(h.height);
  const uint64_t stride = (static_cast<uint64_t>(h.width) * h.bits_per_pixel + 31) / 32 * 4;
  const uint64_t packed = (static_cast<uint64_t>(h.width) * h.bits_per_pixel + 7) / 8;
  // The last row's padding may be missing; every pixel byte must be there.
  const uint64_t last_row = static_cast<uint64_t>(rows - 1);
  const bool fits = h.pixel_offset <= size && last_row <= (size - h.pixel_offset) / stride &&
                    h.pixel_offset + last_row * stride + packed <= size;
  if (!fits) {
    throw BadFrameError(name, "image is truncated: its BMP header promises " +
                                  SizeText(h.width, rows) + " pixels of " +
                                  std::to_string(h.bits_per_pixel) + " bits from byte " +
                                  std::to_string(h.pixel_offset) + ", the file is " +
                                  std::to_string(size) + " bytes");
  }
  std::array<std::array<uint8_t, 3>, 256> palette{};
  bool grey = false;
  if (h.bits_per_pixel == 8) {
    palette = ReadPalette(data, size, h, name);
    grey = std::all_of(palette.begin(), palette.end(),
                       [](const auto& c) { return c[0] == c[1] && c[1] == c[2]; });
  }
  StoredImage img;
  img.width = static_cast<int>(h.width);
  img.height = static_cast<int>(rows);
  img.channels = grey ? 1 : 3;
  img.samples8.resize(static_cast<size_t>(img.width) * img.height * img.channels);
  const size_t bytes_per_pixel = h.bits_per_pixel / 8;
  for (int v = 0; v < img.height; ++v) {
    const int64_t stored_row = h.height > 0 ? rows - 1 - v : v;  // Positive height: bottom-up.
    const uint8_t* src = data + h.pixel_offset + stored_row * stride;
    uint8_t* dst = img.samples8.data() + static_cast<size_t>(v) * img.width * img.channels;
    for (int u = 0; u < img.width; ++u, src += bytes_per_pixel) {
      if (h.bits_per_pixel == 8) {
        const auto& c = palette[*src];
        if (grey) {
          *dst++ = c[0];
        } else {
          dst = std::copy(c.begin(), c.end(), dst);
        }
      } else {  // B, G, R(, unused)
        *dst++ = src[2];
        *dst++ = src[1];
        *dst++ = src[0];
      }
    }
  }
  return img;
}

}  // namespace strux::io
