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
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/png_encode.hpp"
#include "io/pnm_bmp.hpp"
#include "io/scene_graph_io.hpp"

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
// buffer is allocated. PGM/PPM and BMP are decoded by io/pnm_bmp.cpp and JPEG is written with
// libjpeg too, so strux does not link OpenCV's imgcodecs at all (docs/fuzzing.md, "Threads").

namespace strux::io {
namespace {

namespace fs = std::filesystem;

/// Largest image file read into memory, bytes (no depth or colour frame comes near it).
constexpr uintmax_t kMaxFileBytes = uintmax_t{1} << 30;

/// "8-bit 3-channel" and the like, for type errors.
std::string DescribeType(int bit_depth, int channels) {
  return std::to_string(bit_depth) + "-bit " + std::to_string(channels) + "-channel";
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

  /// Reads the headers; false on a corrupt file. `*cmyk` for Adobe CMYK/YCCK files, `*grey`
  /// for single-component ones.
  bool ReadHeader(int* width, int* height, bool* cmyk, bool* grey) {
    if (setjmp(err_.jump)) return false;
    jpeg_create_decompress(&cinfo_);
    created_ = true;
    cinfo_.progress = &err_.progress;
    jpeg_mem_src(&cinfo_, data_, static_cast<unsigned long>(size_));
    jpeg_read_header(&cinfo_, TRUE);
    *width = static_cast<int>(cinfo_.image_width);
    *height = static_cast<int>(cinfo_.image_height);
    *cmyk = cinfo_.jpeg_color_space == JCS_CMYK || cinfo_.jpeg_color_space == JCS_YCCK;
    *grey = cinfo_.num_components == 1;
    return true;
  }

  /// Decodes into `out` (image_width x image_height x `components` bytes) in `space` (grey: 1,
  /// RGB: 3, CMYK: 4 components); false on corrupt data or another component count.
  bool ReadAs(J_COLOR_SPACE space, int components, uint8_t* out) {
    if (setjmp(err_.jump)) return false;
    cinfo_.out_color_space = space;
    jpeg_start_decompress(&cinfo_);
    if (cinfo_.output_components != components) return false;
    ReadScanlines(out, size_t{cinfo_.output_width} * static_cast<size_t>(components));
    return true;
  }

  /// Decodes a single-component JPEG to 8-bit grey into `out` (width x height).
  bool ReadGray(uint8_t* out) { return ReadAs(JCS_GRAYSCALE, 1, out); }

  /// Decodes to RGB8 into `out` (image_width x image_height x 3).
  bool ReadRgb(uint8_t* out) { return ReadAs(JCS_RGB, 3, out); }

  /// Decodes a CMYK/YCCK JPEG to RGB8 into `out` with OpenCV's conversion (Adobe's inverted
  /// CMYK: R = C * K / 255, roughly); `cmyk_rows` holds width x height x 4 bytes. False on
  /// corrupt data.
  bool ReadCmykAsRgb(uint8_t* out, uint8_t* cmyk_rows) {
    if (!ReadAs(JCS_CMYK, 4, cmyk_rows)) return false;
    const size_t pixels = size_t{cinfo_.output_width} * cinfo_.output_height;
    for (size_t i = 0; i < pixels; ++i) {
      const int k = cmyk_rows[4 * i + 3];
      for (int c = 0; c < 3; ++c) {
        out[3 * i + c] = static_cast<uint8_t>(k - (((255 - cmyk_rows[4 * i + c]) * k) >> 8));
      }
    }
    return true;
  }

 private:
  /// All output rows of `stride` bytes into `out` (called under the caller's setjmp).
  void ReadScanlines(uint8_t* out, size_t stride) {
    while (cinfo_.output_scanline < cinfo_.output_height) {
      JSAMPROW row = out + cinfo_.output_scanline * stride;
      jpeg_read_scanlines(&cinfo_, &row, 1);
    }
  }

  const uint8_t* data_;
  size_t size_;
  jpeg_decompress_struct cinfo_{};
  JpegError err_;
  bool created_ = false;
};

/// Decodes the JPEG in `data` after checking its size against `limits` (and the expected size
/// when `check_expected`): single-component files to 8-bit grey when `keep_grey` (as stored,
/// for label images), all others to RGB8 (CMYK/YCCK converted as OpenCV does).
StoredImage DecodeJpeg(const uint8_t* data, size_t size, const std::string& name, const char* what,
                       const ImageLimits& limits, bool check_expected, bool keep_grey) {
  JpegReader reader(data, size);
  int w = 0, h = 0;
  bool cmyk = false, grey = false;
  if (!reader.ReadHeader(&w, &h, &cmyk, &grey)) {
    throw BadFrameError(name, std::string("cannot decode JPEG: ") + reader.error());
  }
  CheckLimits(name, what, w, h, limits, check_expected);
  StoredImage img;
  img.width = w;
  img.height = h;
  img.channels = grey && keep_grey ? 1 : 3;
  img.samples8.resize(static_cast<size_t>(w) * h * img.channels);
  bool ok = false;
  if (img.channels == 1) {
    ok = reader.ReadGray(img.samples8.data());
  } else if (cmyk) {
    std::vector<uint8_t> cmyk_rows(static_cast<size_t>(w) * h * 4);
    ok = reader.ReadCmykAsRgb(img.samples8.data(), cmyk_rows.data());
  } else {
    ok = reader.ReadRgb(img.samples8.data());
  }
  if (!ok) throw BadFrameError(name, std::string("cannot decode JPEG: ") + reader.error());
  return img;
}

/// JPEG quality of WriteColorImage: OpenCV's imwrite default, which strux used before.
constexpr int kJpegQuality = 95;

/// Creates libjpeg's compressor in `cinfo`, writing to `*buffer` (malloc'd, `*length` bytes),
/// and runs it over the RGB8 rows of `color`; false (with the message in `err`) when libjpeg
/// failed. No object with a destructor lives between setjmp and the calls.
bool CompressJpeg(jpeg_compress_struct* cinfo, JpegError* err, unsigned char** buffer,
                  unsigned long* length, const ColorImage& color, int quality) {
  if (setjmp(err->jump)) return false;
  jpeg_create_compress(cinfo);
  jpeg_mem_dest(cinfo, buffer, length);
  cinfo->image_width = static_cast<JDIMENSION>(color.width);
  cinfo->image_height = static_cast<JDIMENSION>(color.height);
  cinfo->input_components = 3;
  cinfo->in_color_space = JCS_RGB;
  jpeg_set_defaults(cinfo);  // 4:2:0 chroma, baseline Huffman: as OpenCV's imwrite.
  jpeg_set_quality(cinfo, quality, TRUE);
  jpeg_start_compress(cinfo, TRUE);
  const size_t stride = static_cast<size_t>(color.width) * 3;
  while (cinfo->next_scanline < cinfo->image_height) {
    JSAMPROW row = const_cast<uint8_t*>(color.data.data()) + cinfo->next_scanline * stride;
    jpeg_write_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_compress(cinfo);
  return true;
}

/// The JPEG file bytes of the RGB8 `color` at `quality` (1..100). Throws std::runtime_error
/// when libjpeg fails.
std::string EncodeJpeg(const ColorImage& color, int quality) {
  if (color.width < 1 || color.height < 1) throw std::runtime_error("empty image");
  jpeg_compress_struct cinfo{};
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = OnJpegError;
  err.mgr.emit_message = OnJpegMessage;
  unsigned char* buffer = nullptr;  // Grown by libjpeg with malloc; freed here.
  unsigned long length = 0;
  const bool ok = CompressJpeg(&cinfo, &err, &buffer, &length, color, quality);
  jpeg_destroy_compress(&cinfo);  // Safe on a zeroed struct (create failed): it checks mem.
  std::string bytes;
  if (ok) bytes.assign(reinterpret_cast<const char*>(buffer), length);
  std::free(buffer);
  if (!ok) throw std::runtime_error(err.message[0] != '\0' ? err.message : "libjpeg failed");
  return bytes;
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

/// Decodes a JPEG (grey kept as stored), PGM/PPM or BMP image after checking the size in its
/// header against `limits`. Other formats are refused without being decoded: a decoder would
/// allocate whatever size their headers claim (fuzz_color_image found a 3.6 GB allocation from
/// a few bytes), and no RGB-D dataset ships them.
StoredImage DecodeStored(const uint8_t* data, size_t size, const std::string& name,
                         const char* what, const ImageLimits& limits, bool check_expected) {
  const auto wh = ImageHeaderSize(data, size);
  if (!wh || IsPng(data, size)) {
    throw BadFrameError(name, std::string("cannot decode ") + what +
                                  " (corrupt or unsupported format): expected a PNG, JPEG, "
                                  "PGM/PPM or BMP file, found none of their headers");
  }
  CheckLimits(name, what, wh->first, wh->second, limits, check_expected);
  StoredImage img;
  if (data[0] == 0xFF) {
    img = DecodeJpeg(data, size, name, what, limits, check_expected, true);
  } else if (data[0] == 'B') {
    img = DecodeBmp(data, size, name);
  } else {
    img = DecodePnm(data, size, name);
  }
  CheckLimits(name, what, img.width, img.height, limits, check_expected);
  return img;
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
  StoredImage m = DecodeStored(data, size, name, "depth image", limits, true);
  if (m.bit_depth != 16 || m.channels != 1) {
    throw BadFrameError(name, "depth image must be 16-bit single-channel, got " +
                                  DescribeType(m.bit_depth, m.channels) + " (" +
                                  SizeText(m.width, m.height) + ")");
  }
  depth.raw = Image<uint16_t>(m.width, m.height, 1);
  depth.raw.data = std::move(m.samples16);
  return depth;
}

DepthImage ReadDepthImage(const std::string& path, double depth_scale, const ImageLimits& limits) {
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    throw BadFrameError(path, "depth scale must be positive, got " + std::to_string(depth_scale));
  }
  const std::vector<uint8_t> bytes = ReadBytes(path);
  return DecodeDepthImage(bytes.data(), bytes.size(), path, depth_scale, limits);
}

GrayImage DecodeGrayImage(const uint8_t* data, size_t size, const std::string& name,
                          const std::string& what, const ImageLimits& limits) {
  if (size == 0) throw BadFrameError(name, "file is empty");
  const std::string must_be = what + " must be 8- or 16-bit single-channel, got ";
  GrayImage out;
  if (IsPng(data, size)) {
    if (const auto wh = PngHeaderSize(data, size))
      CheckLimits(name, what.c_str(), wh->first, wh->second, limits, true);
    auto check = [&](const PngHeader& h) {
      CheckLimits(name, what.c_str(), h.width, h.height, limits, true);
      if (h.color_type != PNG_COLOR_TYPE_GRAY) throw BadFrameError(name, must_be + PngTypeText(h));
    };
    // Peek at the bit depth first: 16-bit ids decode in place, 8-bit ids are widened.
    PngReader peek(data, size);
    PngHeader h;
    if (peek.ReadHeader(&h) && h.bit_depth == 16) {
      out.values = DecodePng<uint16_t>(data, size, name, PngTarget::kGray16, 1, check);
      out.bit_depth = 16;
      return out;
    }
    const Image<uint8_t> ids8 = DecodePng<uint8_t>(data, size, name, PngTarget::kGray8, 1, check);
    out.values = Image<uint16_t>(ids8.width, ids8.height, 1);
    std::copy(ids8.data.begin(), ids8.data.end(), out.values.data.begin());
    return out;
  }
  StoredImage m = DecodeStored(data, size, name, what.c_str(), limits, true);
  if (m.channels != 1) throw BadFrameError(name, must_be + DescribeType(m.bit_depth, m.channels));
  out.bit_depth = m.bit_depth;
  out.values = Image<uint16_t>(m.width, m.height, 1);
  if (m.bit_depth == 16) {
    out.values.data = std::move(m.samples16);
  } else {
    std::copy(m.samples8.begin(), m.samples8.end(), out.values.data.begin());
  }
  return out;
}

GrayImage ReadGrayImage(const std::string& path, const std::string& what,
                        const ImageLimits& limits) {
  const std::vector<uint8_t> bytes = ReadBytes(path);
  return DecodeGrayImage(bytes.data(), bytes.size(), path, what, limits);
}

Image<uint16_t> DecodeLabelImage(const uint8_t* data, size_t size, const std::string& name,
                                 const ImageLimits& limits) {
  return DecodeGrayImage(data, size, name, "label image", limits).values;
}

Image<uint16_t> ReadLabelImage(const std::string& path, const ImageLimits& limits) {
  return ReadGrayImage(path, "label image", limits).values;
}

namespace {

/// A decoded grey or RGB image, 8- or 16-bit, as RGB8: 16-bit samples are scaled by 255/65535
/// and rounded (as OpenCV's convertTo did), grey is replicated to the three channels.
ColorImage StoredToRgb(const StoredImage& m) {
  ColorImage out(m.width, m.height, 3);
  const size_t pixels = static_cast<size_t>(m.width) * m.height;
  auto sample = [&](size_t i) -> uint8_t {
    if (m.bit_depth == 8) return m.samples8[i];
    return static_cast<uint8_t>((2 * uint32_t{m.samples16[i]} + 257) / 514);  // round(v / 257)
  };
  for (size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < 3; ++c) out.data[3 * p + c] = sample(m.channels == 1 ? p : 3 * p + c);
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
    StoredImage rgb = DecodeJpeg(data, size, name, "colour image", limits, false, false);
    ColorImage out(rgb.width, rgb.height, 3);
    out.data = std::move(rgb.samples8);
    return ResizedRgb(std::move(out), width, height);
  }
  const StoredImage m = DecodeStored(data, size, name, "colour image", limits, false);
  return ResizedRgb(StoredToRgb(m), width, height);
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
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") {  // libpng, not OpenCV's codecs (io/png_encode.hpp)
    PngLayout layout;
    layout.width = color.width;
    layout.height = color.height;
    layout.channels = 3;
    WritePng(path, color.data.data(), layout);
    return;
  }
  if (ext != ".jpg" && ext != ".jpeg") {
    throw InputError(path, "cannot write a colour image with extension '" + ext +
                               "': expected .png, .jpg or .jpeg");
  }
  std::string bytes;
  try {
    bytes = EncodeJpeg(color, kJpegQuality);
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot encode JPEG: ") + e.what());
  }
  WriteFileAtomically(path, bytes);
}

}  // namespace strux::io
