#include "io/image_io.hpp"

#include <png.h>
// jpeglib.h needs FILE and size_t declared first.
#include <jpeglib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "io/png_encode.hpp"

// Why PNG and JPEG are decoded with libpng and libjpeg here and not with cv::imdecode: OpenCV
// 4.6 builds its codec registry lazily on the first imread/imdecode/imwrite call, and Debian's
// build registers a GDAL decoder whose constructor calls GDALAllRegister(). That call takes
// GDAL's driver-manager and per-driver mutexes in inconsistent orders, which ThreadSanitizer
// reports as a lock-order inversion inside libgdal on whichever thread decodes first (the
// decode-ahead thread). It does not depend on the imdecode flags (IMREAD_UNCHANGED is -1, which
// has the IMREAD_LOAD_GDAL bit 8 set, but imdecode never honours that flag; imread explicitly
// excludes -1) nor on the data: the first imdecode of three garbage bytes triggers it too. The
// GDAL decoder is last in the registry and only claims NITF/DTED signatures, so it never
// decodes a PNG; only its registration runs. Reading PNG (all depth, label and mask images in
// practice) and JPEG (colour) directly keeps the decode path, and the decode-ahead thread, out
// of OpenCV's codec registry and GDAL; it also lets the size limits apply before any pixel
// buffer is allocated. PGM/PPM and BMP still use OpenCV (docs/fuzzing.md, "Threads").

namespace strux::io {
namespace {

namespace fs = std::filesystem;

/// Largest image file read into memory, bytes (no depth or colour frame comes near it).
constexpr uintmax_t kMaxFileBytes = uintmax_t{1} << 30;

std::string SizeText(int64_t w, int64_t h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string DescribeType(const cv::Mat& m) {
  const char* depth = "unknown-depth";
  switch (m.depth()) {
    case CV_8U:
      depth = "8-bit";
      break;
    case CV_8S:
      depth = "8-bit signed";
      break;
    case CV_16U:
      depth = "16-bit";
      break;
    case CV_16S:
      depth = "16-bit signed";
      break;
    case CV_32S:
      depth = "32-bit integer";
      break;
    case CV_32F:
      depth = "32-bit float";
      break;
    case CV_64F:
      depth = "64-bit float";
      break;
    default:
      break;
  }
  return std::string(depth) + " " + std::to_string(m.channels()) + "-channel";
}

/// Reads the whole regular file into memory (so that a missing, non-regular or unreadable file
/// gets its own message and the decoders only ever see bytes).
std::vector<uint8_t> ReadBytes(const std::string& path) {
  RequireRegularFile<BadFrameError>(path);
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw BadFrameError(path, "cannot read file size: " + ec.message());
  if (size == 0) throw BadFrameError(path, "file is empty");
  if (size > kMaxFileBytes) {
    throw BadFrameError(path, "file is " + std::to_string(size) +
                                  " bytes, expected an image of at "
                                  "most " +
                                  std::to_string(kMaxFileBytes) + " bytes");
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw BadFrameError(path, "cannot open file for reading");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  const size_t got = std::fread(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  if (got != bytes.size()) throw BadFrameError(path, "read error (file changed while reading?)");
  return bytes;
}

uint32_t Be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

bool IsPng(const uint8_t* h, size_t n) {
  static constexpr std::array<uint8_t, 8> kSig{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return n >= kSig.size() && std::equal(kSig.begin(), kSig.end(), h);
}

std::optional<std::pair<int, int>> PngHeaderSize(const uint8_t* h, size_t n) {
  if (n < 24 || !IsPng(h, n) || std::memcmp(h + 12, "IHDR", 4) != 0) return std::nullopt;
  const uint32_t w = Be32(h + 16), hgt = Be32(h + 20);
  if (w == 0 || hgt == 0 || w > 0x7fffffffu || hgt > 0x7fffffffu) return std::nullopt;
  return std::make_pair(static_cast<int>(w), static_cast<int>(hgt));
}

/// JPEG: walks the marker segments from SOI to the first start-of-frame marker.
std::optional<std::pair<int, int>> JpegHeaderSize(const uint8_t* h, size_t n) {
  if (n < 4 || h[0] != 0xFF || h[1] != 0xD8) return std::nullopt;
  size_t i = 2;
  while (i + 4 <= n) {
    if (h[i] != 0xFF) return std::nullopt;
    const uint8_t marker = h[i + 1];
    if (marker == 0xFF) {  // Fill byte.
      ++i;
      continue;
    }
    const size_t len = (size_t{h[i + 2]} << 8) | h[i + 3];
    if (len < 2) return std::nullopt;
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (i + 9 > n) return std::nullopt;
      const int hgt = (h[i + 5] << 8) | h[i + 6];
      const int w = (h[i + 7] << 8) | h[i + 8];
      if (w == 0 || hgt == 0) return std::nullopt;
      return std::make_pair(w, hgt);
    }
    i += 2 + len;
  }
  return std::nullopt;
}

/// PGM/PPM (P2, P3, P5, P6): magic, then width, height and maxval as decimal tokens separated
/// by whitespace, '#' comments only where a token may start. Stricter than OpenCV's reader on
/// purpose: a header read differently here and there could pass the size check with one size
/// and be decoded with another (fuzz_depth_png found "4444#44445"). With `need_payload`, binary
/// files must also hold all the pixel bytes the header promises (a truncated file is refused
/// before OpenCV allocates and decodes it).
std::optional<std::pair<int, int>> PnmHeaderSize(const uint8_t* h, size_t n, bool need_payload) {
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
  if (need_payload && (h[1] == '5' || h[1] == '6')) {
    const int64_t bytes = v[0] * v[1] * (h[1] == '6' ? 3 : 1) * (v[2] > 255 ? 2 : 1);
    if (static_cast<int64_t>(n - i - 1) < bytes) return std::nullopt;  // Truncated.
  }
  return std::make_pair(static_cast<int>(v[0]), static_cast<int>(v[1]));
}

/// BMP: "BM", then the BITMAPINFOHEADER's signed 32-bit width and height (negative height: a
/// top-down image) at bytes 18 and 22, little-endian.
std::optional<std::pair<int, int>> BmpHeaderSize(const uint8_t* h, size_t n) {
  if (n < 26 || h[0] != 'B' || h[1] != 'M') return std::nullopt;
  auto le32 = [&](size_t o) {
    return static_cast<int32_t>(uint32_t{h[o]} | (uint32_t{h[o + 1]} << 8) |
                                (uint32_t{h[o + 2]} << 16) | (uint32_t{h[o + 3]} << 24));
  };
  const int64_t w = le32(18), hgt = std::abs(int64_t{le32(22)});
  if (w <= 0 || hgt <= 0 || hgt > 0x7fffffff) return std::nullopt;
  return std::make_pair(static_cast<int>(w), static_cast<int>(hgt));
}

/// Throws BadFrameError naming `name` when a `w` x `h` image is outside `limits`.
void CheckLimits(const std::string& name, const char* what, int64_t w, int64_t h,
                 const ImageLimits& limits, bool check_expected) {
  if (w * h > limits.max_pixels) {
    throw BadFrameError(name, std::string(what) + " is " + SizeText(w, h) + " (" +
                                  std::to_string(w * h) + " pixels), more than the limit of " +
                                  std::to_string(limits.max_pixels) + " pixels");
  }
  if (!check_expected) return;
  const bool w_bad = limits.expected_width > 0 && w != limits.expected_width;
  const bool h_bad = limits.expected_height > 0 && h != limits.expected_height;
  if (w_bad || h_bad) {
    throw BadFrameError(name, std::string(what) + " is " + SizeText(w, h) + ", expected " +
                                  SizeText(limits.expected_width, limits.expected_height) +
                                  " like the dataset's other frames");
  }
}

// ---------------------------------------------------------------------------------------------
// PNG through libpng. libpng reports errors by longjmp; the functions that call into it
// (ReadHeader, ReadRows) hold no object with a destructor, and all C++ allocation happens
// between those calls.

/// Bytes being decoded and the first error message libpng reported.
struct PngInput {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  char error[256] = {0};
};

void PngError(png_structp png, png_const_charp msg) {
  auto* in = static_cast<PngInput*>(png_get_error_ptr(png));
  if (in->error[0] == '\0') std::snprintf(in->error, sizeof(in->error), "%s", msg);
  png_longjmp(png, 1);
}

void PngWarning(png_structp, png_const_charp) {}  // Ancillary-chunk complaints are not errors.

void PngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* in = static_cast<PngInput*>(png_get_io_ptr(png));
  if (n > in->size - in->pos) png_error(png, "file is truncated");
  std::memcpy(out, in->data + in->pos, n);
  in->pos += n;
}

/// The stored pixel layout of a PNG (IHDR).
struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0;
  int color_type = 0;
};

/// What to decode a PNG into.
enum class PngTarget { kGray16, kGray8, kRgb8 };

class PngReader {
 public:
  PngReader(const uint8_t* data, size_t size) {
    in_.data = data;
    in_.size = size;
    png_ = png_create_read_struct(PNG_LIBPNG_VER_STRING, &in_, PngError, PngWarning);
    if (png_ != nullptr) info_ = png_create_info_struct(png_);
  }
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;
  ~PngReader() { png_destroy_read_struct(&png_, &info_, nullptr); }

  const char* error() const { return in_.error[0] != '\0' ? in_.error : "cannot decode PNG"; }

  /// Reads the chunks up to the image data; false on a corrupt header.
  bool ReadHeader(PngHeader* h) {
    if (png_ == nullptr || info_ == nullptr) return false;
    if (setjmp(png_jmpbuf(png_))) return false;
    png_set_read_fn(png_, &in_, PngRead);
    // Ancillary chunks (ICC profiles, text) are capped so that a compressed chunk cannot
    // inflate to gigabytes; pixel data is bounded by the size limits checked after this.
    png_set_chunk_malloc_max(png_, 8u << 20);
    png_set_user_limits(png_, 0x7fffffffu, 0x7fffffffu);
    png_read_info(png_, info_);
    png_uint_32 w = 0, hgt = 0;
    int interlace = 0;
    png_get_IHDR(png_, info_, &w, &hgt, &h->bit_depth, &h->color_type, &interlace, nullptr,
                 nullptr);
    h->width = w;
    h->height = hgt;
    return true;
  }

  /// Sets the transforms to `target` and returns the decoded row size in bytes (0 on error).
  size_t Prepare(const PngHeader& h, PngTarget target) {
    if (setjmp(png_jmpbuf(png_))) return 0;
    if (target == PngTarget::kRgb8) {
      if (h.color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png_);
      if (h.bit_depth == 16) png_set_scale_16(png_);
      if (h.color_type == PNG_COLOR_TYPE_GRAY || h.color_type == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png_);
      if (h.bit_depth < 8 && h.color_type == PNG_COLOR_TYPE_GRAY)
        png_set_expand_gray_1_2_4_to_8(png_);
      if (h.color_type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png_);
    } else if (target == PngTarget::kGray8 && h.bit_depth < 8) {
      png_set_expand_gray_1_2_4_to_8(png_);
    }
    if (h.bit_depth == 16 && target == PngTarget::kGray16) png_set_swap(png_);  // Host order.
    png_set_interlace_handling(png_);
    png_read_update_info(png_, info_);
    return png_get_rowbytes(png_, info_);
  }

  /// Decodes all rows into `rows` (one pointer per row); false on corrupt data.
  bool ReadRows(png_bytep* rows) {
    if (setjmp(png_jmpbuf(png_))) return false;
    png_read_image(png_, rows);
    return true;
  }

 private:
  PngInput in_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

std::string PngTypeText(const PngHeader& h) {
  const char* kind = h.color_type == PNG_COLOR_TYPE_GRAY         ? "1-channel"
                     : h.color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? "2-channel (grey + alpha)"
                     : h.color_type == PNG_COLOR_TYPE_RGB        ? "3-channel"
                     : h.color_type == PNG_COLOR_TYPE_RGBA       ? "4-channel"
                                                                 : "palette";
  return std::to_string(h.bit_depth) + "-bit " + kind;
}

// ---------------------------------------------------------------------------------------------
// JPEG through libjpeg, for the same reason as PNG (colour frames of 7-Scenes, ScanNet, SUN):
// the decode-ahead thread stays out of OpenCV's codec registry. libjpeg reports errors through
// error_exit, which longjmps back into the JpegReader call that set the jump (those calls hold no
// object with a destructor).

/// libjpeg's error manager with the jump target and the message of the first error.
struct JpegError {
  jpeg_error_mgr mgr;
  jpeg_progress_mgr progress;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {0};
};

/// Progressive scans past which a JPEG is refused: each scan re-reads the whole coefficient
/// buffer, so a few kilobytes of tiny scans could take minutes ("scan bombs"); real encoders
/// write about ten.
constexpr int kMaxJpegScans = 256;

[[noreturn]] void OnJpegError(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  if (e->message[0] == '\0') (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

void OnJpegMessage(j_common_ptr, int) {}  // Corrupt-data warnings: the image is still decoded.

void OnJpegProgress(j_common_ptr cinfo) {
  if (cinfo->is_decompressor == 0) return;
  auto* d = reinterpret_cast<j_decompress_ptr>(cinfo);
  if (d->input_scan_number > kMaxJpegScans) {
    auto* e = reinterpret_cast<JpegError*>(cinfo->err);
    std::snprintf(e->message, sizeof(e->message), "more than %d progressive scans", kMaxJpegScans);
    std::longjmp(e->jump, 1);
  }
}

class JpegReader {
 public:
  JpegReader(const uint8_t* data, size_t size) : data_(data), size_(size) {
    cinfo_.err = jpeg_std_error(&err_.mgr);
    err_.mgr.error_exit = OnJpegError;
    err_.mgr.emit_message = OnJpegMessage;
    err_.progress.progress_monitor = OnJpegProgress;
  }
  JpegReader(const JpegReader&) = delete;
  JpegReader& operator=(const JpegReader&) = delete;
  ~JpegReader() {
    if (created_) jpeg_destroy_decompress(&cinfo_);
  }

  const char* error() const { return err_.message[0] != '\0' ? err_.message : "corrupt JPEG"; }

  /// Reads the headers; false on a corrupt file. `*cmyk` for Adobe CMYK/YCCK files.
  bool ReadHeader(int* width, int* height, bool* cmyk) {
    if (setjmp(err_.jump)) return false;
    jpeg_create_decompress(&cinfo_);
    created_ = true;
    cinfo_.progress = &err_.progress;
    jpeg_mem_src(&cinfo_, data_, static_cast<unsigned long>(size_));
    jpeg_read_header(&cinfo_, TRUE);
    *width = static_cast<int>(cinfo_.image_width);
    *height = static_cast<int>(cinfo_.image_height);
    *cmyk = cinfo_.jpeg_color_space == JCS_CMYK || cinfo_.jpeg_color_space == JCS_YCCK;
    return true;
  }

  /// Decodes to RGB8 into `out` (image_width x image_height x 3); false on corrupt data.
  bool ReadRgb(uint8_t* out) {
    if (setjmp(err_.jump)) return false;
    cinfo_.out_color_space = JCS_RGB;
    jpeg_start_decompress(&cinfo_);
    if (cinfo_.output_components != 3) return false;
    const size_t stride = static_cast<size_t>(cinfo_.output_width) * 3;
    while (cinfo_.output_scanline < cinfo_.output_height) {
      JSAMPROW row = out + cinfo_.output_scanline * stride;
      jpeg_read_scanlines(&cinfo_, &row, 1);
    }
    return true;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  jpeg_decompress_struct cinfo_{};
  JpegError err_;
  bool created_ = false;
};

/// Decodes the JPEG in `data` to RGB8 after checking its size; std::nullopt for CMYK/YCCK files
/// (left to OpenCV, which converts them).
std::optional<ColorImage> DecodeJpegRgb(const uint8_t* data, size_t size, const std::string& name,
                                        const ImageLimits& limits) {
  JpegReader reader(data, size);
  int w = 0, h = 0;
  bool cmyk = false;
  if (!reader.ReadHeader(&w, &h, &cmyk)) {
    throw BadFrameError(name, std::string("cannot decode JPEG: ") + reader.error());
  }
  CheckLimits(name, "colour image", w, h, limits, false);
  if (cmyk) return std::nullopt;
  ColorImage rgb(w, h, 3);
  if (!reader.ReadRgb(rgb.data.data())) {
    throw BadFrameError(name, std::string("cannot decode JPEG: ") + reader.error());
  }
  return rgb;
}

/// Decodes a PNG into a `channels`-channel image of T with the header checks done by `check`
/// (called before any pixel buffer is allocated; it throws to reject).
template <typename T, typename Check>
Image<T> DecodePng(const uint8_t* data, size_t size, const std::string& name, PngTarget target,
                   int channels, Check check) {
  PngReader reader(data, size);
  PngHeader h;
  if (!reader.ReadHeader(&h)) {
    throw BadFrameError(name, std::string("cannot decode PNG: ") + reader.error());
  }
  check(h);
  const size_t row_bytes = reader.Prepare(h, target);
  const size_t want = static_cast<size_t>(h.width) * channels * sizeof(T);
  if (row_bytes == 0 || row_bytes != want) {
    throw BadFrameError(name, std::string("cannot decode PNG: ") +
                                  (row_bytes == 0 ? reader.error() : "unexpected row layout"));
  }
  Image<T> img(static_cast<int>(h.width), static_cast<int>(h.height), channels);
  std::vector<png_bytep> rows(h.height);
  for (size_t v = 0; v < rows.size(); ++v) {
    rows[v] = reinterpret_cast<png_bytep>(img.data.data() + v * h.width * channels);
  }
  if (!reader.ReadRows(rows.data())) {
    throw BadFrameError(name, std::string("cannot decode PNG: ") + reader.error());
  }
  return img;
}

/// Decodes a JPEG, PGM/PPM or BMP image with OpenCV (flags IMREAD_UNCHANGED) after checking the
/// size in its header. Other formats are refused without being decoded: OpenCV would allocate
/// whatever size their headers claim (fuzz_color_image found a 3.6 GB allocation from a few
/// bytes), and no RGB-D dataset ships them.
cv::Mat DecodeWithOpenCv(const uint8_t* data, size_t size, const std::string& name,
                         const char* what, const ImageLimits& limits, bool check_expected) {
  const auto wh = ImageHeaderSize(data, size);
  if (!wh) {
    throw BadFrameError(name, std::string("cannot decode ") + what +
                                  " (corrupt or unsupported format): expected a PNG, JPEG, "
                                  "PGM/PPM or BMP file, found none of their headers");
  }
  CheckLimits(name, what, wh->first, wh->second, limits, check_expected);
  if (size > 0 && data[0] == 'P' && !PnmHeaderSize(data, size, true)) {
    throw BadFrameError(name, std::string(what) + " is truncated: its PGM/PPM header promises " +
                                  SizeText(wh->first, wh->second) +
                                  " pixels, the file holds fewer");
  }
  cv::Mat m;
  try {
    const cv::Mat buf(1, static_cast<int>(std::min<size_t>(size, 0x7fffffff)), CV_8UC1,
                      const_cast<uint8_t*>(data));
    m = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw BadFrameError(name, std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throw BadFrameError(name, "cannot decode image (corrupt or unsupported format)");
  CheckLimits(name, what, m.cols, m.rows, limits, check_expected);
  return m;
}

}  // namespace

std::optional<std::pair<int, int>> ImageHeaderSize(const uint8_t* data, size_t size) {
  if (data == nullptr) return std::nullopt;
  if (auto wh = PngHeaderSize(data, size)) return wh;
  if (auto wh = JpegHeaderSize(data, size)) return wh;
  if (auto wh = BmpHeaderSize(data, size)) return wh;
  return PnmHeaderSize(data, size, false);
}

std::optional<std::pair<int, int>> ReadImageHeaderSize(const std::string& path) {
  if (NotARegularFile(path)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  // JPEG headers can carry EXIF thumbnails before the frame header; 64 KiB covers those.
  std::vector<uint8_t> h(64 * 1024);
  in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()));
  h.resize(static_cast<size_t>(in.gcount()));
  return ImageHeaderSize(h.data(), h.size());
}

std::optional<std::pair<int, int>> ReadPngSize(const std::string& path) {
  if (NotARegularFile(path)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::array<uint8_t, 24> h{};
  if (!in.read(reinterpret_cast<char*>(h.data()), h.size())) return std::nullopt;
  return PngHeaderSize(h.data(), h.size());
}

DepthImage DecodeDepthImage(const uint8_t* data, size_t size, const std::string& name,
                            double depth_scale, const ImageLimits& limits) {
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    throw BadFrameError(name, "depth scale must be positive, got " + std::to_string(depth_scale));
  }
  if (size == 0) throw BadFrameError(name, "file is empty");
  DepthImage depth;
  depth.depth_scale = depth_scale;
  if (IsPng(data, size)) {
    // The raw IHDR size first: libpng would stop at a hand-edited header's CRC instead.
    if (const auto wh = PngHeaderSize(data, size))
      CheckLimits(name, "depth image", wh->first, wh->second, limits, true);
    depth.raw = DecodePng<uint16_t>(data, size, name, PngTarget::kGray16, 1, [&](const auto& h) {
      CheckLimits(name, "depth image", h.width, h.height, limits, true);
      if (h.bit_depth != 16 || h.color_type != PNG_COLOR_TYPE_GRAY) {
        throw BadFrameError(name, "depth image must be 16-bit single-channel, got " +
                                      PngTypeText(h) + " (" + SizeText(h.width, h.height) + ")");
      }
    });
    return depth;
  }
  const cv::Mat m = DecodeWithOpenCv(data, size, name, "depth image", limits, true);
  if (m.type() != CV_16UC1) {
    throw BadFrameError(name, "depth image must be 16-bit single-channel, got " + DescribeType(m) +
                                  " (" + SizeText(m.cols, m.rows) + ")");
  }
  depth.raw = Image<uint16_t>(m.cols, m.rows, 1);
  for (int v = 0; v < m.rows; ++v) {
    const uint16_t* row = m.ptr<uint16_t>(v);
    std::copy(row, row + m.cols, depth.raw.data.begin() + static_cast<size_t>(v) * m.cols);
  }
  return depth;
}

DepthImage ReadDepthImage(const std::string& path, double depth_scale, const ImageLimits& limits) {
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    throw BadFrameError(path, "depth scale must be positive, got " + std::to_string(depth_scale));
  }
  const std::vector<uint8_t> bytes = ReadBytes(path);
  return DecodeDepthImage(bytes.data(), bytes.size(), path, depth_scale, limits);
}

Image<uint16_t> DecodeLabelImage(const uint8_t* data, size_t size, const std::string& name,
                                 const ImageLimits& limits) {
  if (size == 0) throw BadFrameError(name, "file is empty");
  if (IsPng(data, size)) {
    if (const auto wh = PngHeaderSize(data, size))
      CheckLimits(name, "label image", wh->first, wh->second, limits, true);
    auto check = [&](const PngHeader& h) {
      CheckLimits(name, "label image", h.width, h.height, limits, true);
      if (h.color_type != PNG_COLOR_TYPE_GRAY) {
        throw BadFrameError(
            name, "label image must be 8- or 16-bit single-channel, got " + PngTypeText(h));
      }
    };
    // Peek at the bit depth first: 16-bit ids decode in place, 8-bit ids are widened.
    PngReader peek(data, size);
    PngHeader h;
    if (peek.ReadHeader(&h) && h.bit_depth == 16) {
      return DecodePng<uint16_t>(data, size, name, PngTarget::kGray16, 1, check);
    }
    const Image<uint8_t> ids8 = DecodePng<uint8_t>(data, size, name, PngTarget::kGray8, 1, check);
    Image<uint16_t> ids(ids8.width, ids8.height, 1);
    std::copy(ids8.data.begin(), ids8.data.end(), ids.data.begin());
    return ids;
  }
  const cv::Mat m = DecodeWithOpenCv(data, size, name, "label image", limits, true);
  if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U)) {
    throw BadFrameError(name,
                        "label image must be 8- or 16-bit single-channel, got " + DescribeType(m));
  }
  cv::Mat m16;
  m.convertTo(m16, CV_16U);
  Image<uint16_t> ids(m16.cols, m16.rows, 1);
  for (int v = 0; v < m16.rows; ++v) {
    const uint16_t* row = m16.ptr<uint16_t>(v);
    std::copy(row, row + m16.cols, ids.data.begin() + static_cast<size_t>(v) * m16.cols);
  }
  return ids;
}

Image<uint16_t> ReadLabelImage(const std::string& path, const ImageLimits& limits) {
  const std::vector<uint8_t> bytes = ReadBytes(path);
  return DecodeLabelImage(bytes.data(), bytes.size(), path, limits);
}

namespace {

/// `m` (BGR/BGRA/grey, 8-bit) to RGB8 of `width` x `height` (0: keep the size).
ColorImage ToRgb(cv::Mat m, int width, int height, const std::string& name) {
  int code = 0;
  switch (m.channels()) {
    case 1:
      code = cv::COLOR_GRAY2RGB;
      break;
    case 3:
      code = cv::COLOR_BGR2RGB;
      break;
    case 4:
      code = cv::COLOR_BGRA2RGB;
      break;
    default:
      throw BadFrameError(name,
                          "colour image must have 1, 3 or 4 channels, got " + DescribeType(m));
  }
  if (width > 0 && height > 0 && (m.cols != width || m.rows != height)) {
    cv::Mat resized;
    const bool shrink = width < m.cols && height < m.rows;
    cv::resize(m, resized, cv::Size(width, height), 0, 0,
               shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    m = resized;
  }
  // Convert straight into the result's buffer (cvtColor reuses a destination of the right size).
  ColorImage out(m.cols, m.rows, 3);
  cv::Mat dst(m.rows, m.cols, CV_8UC3, out.data.data());
  cv::cvtColor(m, dst, code);
  if (dst.ptr<uint8_t>(0) != out.data.data()) {
    for (int v = 0; v < dst.rows; ++v) {
      const uint8_t* row = dst.ptr<uint8_t>(v);
      std::copy(row, row + 3 * dst.cols, out.data.begin() + static_cast<size_t>(v) * 3 * dst.cols);
    }
  }
  return out;
}

}  // namespace

namespace {

/// `rgb` resized to `width` x `height` (area interpolation when shrinking); unchanged when
/// either is <= 0 or the size already matches.
ColorImage ResizedRgb(ColorImage rgb, int width, int height) {
  if (width <= 0 || height <= 0 || (rgb.width == width && rgb.height == height)) return rgb;
  // A plain resize keeps the channel order, so RGB stays RGB.
  const cv::Mat m(rgb.height, rgb.width, CV_8UC3, rgb.data.data());
  ColorImage out(width, height, 3);
  cv::Mat dst(height, width, CV_8UC3, out.data.data());
  const bool shrink = width < m.cols && height < m.rows;
  cv::resize(m, dst, cv::Size(width, height), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (dst.ptr<uint8_t>(0) != out.data.data()) {
    for (int v = 0; v < height; ++v) {
      const uint8_t* row = dst.ptr<uint8_t>(v);
      std::copy(row, row + 3 * width, out.data.begin() + static_cast<size_t>(v) * 3 * width);
    }
  }
  return out;
}

}  // namespace

ColorImage DecodeColorImage(const uint8_t* data, size_t size, const std::string& name, int width,
                            int height, const ImageLimits& limits) {
  if (size == 0) throw BadFrameError(name, "file is empty");
  if (IsPng(data, size)) {
    if (const auto wh = PngHeaderSize(data, size))
      CheckLimits(name, "colour image", wh->first, wh->second, limits, false);
    ColorImage rgb = DecodePng<uint8_t>(data, size, name, PngTarget::kRgb8, 3, [&](const auto& h) {
      CheckLimits(name, "colour image", h.width, h.height, limits, false);
    });
    return ResizedRgb(std::move(rgb), width, height);
  }
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) {
    if (auto rgb = DecodeJpegRgb(data, size, name, limits)) {
      return ResizedRgb(std::move(*rgb), width, height);
    }
  }
  cv::Mat m = DecodeWithOpenCv(data, size, name, "colour image", limits, false);
  if (m.depth() == CV_16U) {
    m.convertTo(m, CV_8U, 1.0 / 257.0);
  } else if (m.depth() != CV_8U) {
    throw BadFrameError(name, "colour image must be 8- or 16-bit, got " + DescribeType(m));
  }
  return ToRgb(m, width, height, name);
}

ColorImage ReadColorImage(const std::string& path, int width, int height,
                          const ImageLimits& limits) {
  const std::vector<uint8_t> bytes = ReadBytes(path);
  return DecodeColorImage(bytes.data(), bytes.size(), path, width, height, limits);
}

std::optional<double> MedianDepthM(const DepthImage& depth) {
  // A strided sample (about 20k pixels for VGA) is plenty for a median and keeps this cheap.
  const size_t n = depth.raw.data.size();
  const size_t step = std::max<size_t>(1, n / 20000);
  std::vector<uint16_t> valid;
  valid.reserve(n / step + 1);
  for (size_t i = 0; i < n; i += step) {
    if (DepthImage::IsValid(depth.raw.data[i])) valid.push_back(depth.raw.data[i]);
  }
  if (valid.empty()) {
    // The sample may miss sparse valid pixels; fall back to a full scan.
    for (size_t i = 0; i < n; ++i) {
      if (DepthImage::IsValid(depth.raw.data[i])) valid.push_back(depth.raw.data[i]);
    }
  }
  if (valid.empty()) return std::nullopt;
  auto mid = valid.begin() + valid.size() / 2;
  std::nth_element(valid.begin(), mid, valid.end());
  return *mid / depth.depth_scale;
}

void CheckDepthPlausible(const DepthImage& depth, const std::string& path) {
  const auto median = MedianDepthM(depth);
  if (!median) throw BadFrameError(path, "depth image has no valid pixels (all 0 or 65535)");
  if (*median > 20.0 || *median < 0.1) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "depth scale looks wrong: median %.3g m with scale %g; pass --depth-scale",
                  *median, depth.depth_scale);
    throw BadFrameError(path, buf);
  }
}

void WriteDepthPng(const std::string& path, const DepthImage& depth) {
  PngLayout layout;
  layout.width = depth.width();
  layout.height = depth.height();
  layout.bit_depth = 16;
  WritePng(path, depth.raw.data.data(), layout);
}

void WriteColorImage(const std::string& path, const ColorImage& color) {
  if (color.channels != 3) throw InputError(path, "colour image must have 3 channels");
  cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<uint8_t*>(color.data.data()));
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".png" || ext == ".PNG") {  // libpng, not OpenCV's codecs (io/png_encode.hpp)
    PngLayout layout;
    layout.width = color.width;
    layout.height = color.height;
    layout.channels = 3;
    WritePng(path, color.data.data(), layout);
    return;
  }
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot write colour image: ") + e.what());
  }
  if (!ok) throw InputError(path, "cannot write colour image");
}

}  // namespace strux::io
