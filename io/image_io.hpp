#pragma once
/// \file image_io.hpp
/// Decoding of depth, label and colour images into strux's core image types, with checks that
/// name the file and the problem (BadFrameError). libpng, libjpeg and the PGM/PPM and BMP
/// decoders (io/pnm_bmp.hpp) stay inside io/; callers see strux types only.
///
/// Sizes are checked from the file's header (PNG IHDR, JPEG SOF, PGM/PPM header) against
/// ImageLimits before any pixel buffer is allocated, so a small file whose header claims
/// 65536x65536 fails in microseconds instead of allocating gigabytes. PNG is decoded with libpng
/// and JPEG with libjpeg (see image_io.cpp for why not through OpenCV), binary PGM/PPM and
/// uncompressed BMP by io/pnm_bmp.cpp; other formats are refused. No OpenCV codec is used.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/errors.hpp"
#include "strux/geometry/image.hpp"

namespace strux::io {

/// Size limits checked against an image's header before it is decoded.
struct ImageLimits {
  int64_t max_pixels = int64_t{8192} * 8192;  ///< Largest width * height accepted, pixels.
  int expected_width = 0;   ///< > 0: reject any other width (the dataset's resolution), pixels.
  int expected_height = 0;  ///< > 0: reject any other height, pixels.
};

/// Width and height from the header of a PNG, JPEG, BMP or PGM/PPM image held in memory, without
/// decoding it; std::nullopt for another format or a truncated/invalid header. Sizes up to
/// 2^31-1 are returned as found (limits are the caller's business).
std::optional<std::pair<int, int>> ImageHeaderSize(const uint8_t* data, size_t size);

/// Width and height from the header of the image file at `path` (ImageHeaderSize on its first
/// bytes); std::nullopt when it is missing, not a regular file or not a PNG/JPEG/PGM/PPM.
std::optional<std::pair<int, int>> ReadImageHeaderSize(const std::string& path);

/// Width and height of the PNG at `path` from its IHDR chunk, without decoding it;
/// std::nullopt when the file is missing, not a regular file or not a PNG.
std::optional<std::pair<int, int>> ReadPngSize(const std::string& path);

/// Decodes the 16-bit single-channel depth image in `data` (PNG in practice; `name` names it in
/// errors) with raw units per metre `depth_scale` (> 0). Throws BadFrameError for a corrupt
/// image, one outside `limits` (checked before decoding), or one that is not 16-bit
/// single-channel (8-bit or 3-channel depth is rejected, not guessed).
DepthImage DecodeDepthImage(const uint8_t* data, size_t size, const std::string& name,
                            double depth_scale, const ImageLimits& limits = {});

/// Reads the file at `path` (a regular file: FIFOs, devices and folders are refused without
/// being opened) and decodes it with DecodeDepthImage. Throws BadFrameError naming the file.
DepthImage ReadDepthImage(const std::string& path, double depth_scale,
                          const ImageLimits& limits = {});

/// Decodes an 8- or 16-bit single-channel label image (class, instance or mask ids; PNG in
/// practice) in `data` to 16-bit ids, values kept as stored. Throws BadFrameError naming `name`
/// for a corrupt image, one outside `limits` or one that is not single-channel 8/16-bit.
Image<uint16_t> DecodeLabelImage(const uint8_t* data, size_t size, const std::string& name,
                                 const ImageLimits& limits = {});

/// Reads the regular file at `path` and decodes it with DecodeLabelImage.
Image<uint16_t> ReadLabelImage(const std::string& path, const ImageLimits& limits = {});

/// A single-channel image and the sample size it was stored with.
struct GrayImage {
  Image<uint16_t> values;  ///< Samples as stored (8-bit ones widened, not rescaled).
  int bit_depth = 8;       ///< Bits per stored sample: 8 or 16.
};

/// DecodeLabelImage that also reports the stored bit depth (for images that must be 8- or
/// 16-bit: confidences, instance ids, masks); `what` names the image in errors ("confidence
/// image must be 8- or 16-bit single-channel, got ...").
GrayImage DecodeGrayImage(const uint8_t* data, size_t size, const std::string& name,
                          const std::string& what, const ImageLimits& limits = {});

/// Reads the regular file at `path` and decodes it with DecodeGrayImage.
GrayImage ReadGrayImage(const std::string& path, const std::string& what,
                        const ImageLimits& limits = {});

/// Decodes the colour image in `data` (PNG, JPEG, PPM/PGM, BMP) to RGB8. Grey and RGBA images are
/// converted, 16-bit colour is scaled to 8 bits. When `width`/`height` are > 0 and differ from
/// the image's, it is resized to them (area interpolation). `limits.max_pixels` applies to the
/// stored image (its expected size is not enforced: callers resize). Throws BadFrameError naming
/// `name` for a corrupt image or one over the limit.
ColorImage DecodeColorImage(const uint8_t* data, size_t size, const std::string& name,
                            int width = 0, int height = 0, const ImageLimits& limits = {});

/// Reads the regular file at `path` and decodes it with DecodeColorImage.
ColorImage ReadColorImage(const std::string& path, int width = 0, int height = 0,
                          const ImageLimits& limits = {});

/// Median of the valid depths of `depth` in metres (a strided sample of the pixels), or
/// std::nullopt when the image has no valid pixel (raw 0 and 65535 are invalid).
std::optional<double> MedianDepthM(const DepthImage& depth);

/// Checks that depth decoded from `path` is usable: throws BadFrameError when it has no valid
/// pixel, or when its median depth is outside [0.1, 20] m, which for an RGB-D sensor means the
/// depth scale is wrong ("depth scale looks wrong: median X m with scale S; pass --depth-scale").
void CheckDepthPlausible(const DepthImage& depth, const std::string& path);

/// Writes `depth.raw` as a 16-bit PNG at `path`. Throws InputError when it cannot be written.
void WriteDepthPng(const std::string& path, const DepthImage& depth);

/// Writes the RGB8 `color` at `path` (replaced atomically) as PNG (libpng) or JPEG (libjpeg,
/// quality 95), chosen by the extension: .png, .jpg or .jpeg, any case. Throws InputError for
/// another extension or when it cannot be written.
void WriteColorImage(const std::string& path, const ColorImage& color);

}  // namespace strux::io
