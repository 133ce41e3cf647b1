#pragma once
/// \file image_io.hpp
/// Decoding of depth and colour images into strux's core image types, with checks that name the
/// file and the problem (BadFrameError). OpenCV stays inside io/; callers see strux types only.

#include <optional>
#include <string>
#include <utility>

#include "io/errors.hpp"
#include "strux/geometry/image.hpp"

namespace strux::io {

/// Decodes the 16-bit single-channel depth image at `path` (PNG in practice) with raw units per
/// metre `depth_scale` (> 0). Throws BadFrameError for a missing, unreadable or corrupt file, or
/// an image that is not 16-bit single-channel (8-bit or 3-channel depth is rejected, not guessed).
DepthImage ReadDepthImage(const std::string& path, double depth_scale);

/// Decodes the colour image at `path` (PNG, JPEG, ...) to RGB8. Grey and RGBA images are
/// converted, 16-bit colour is scaled to 8 bits. When `width`/`height` are > 0 and differ from
/// the image's, it is resized to them (area interpolation). Throws BadFrameError for a missing,
/// unreadable or corrupt file.
ColorImage ReadColorImage(const std::string& path, int width = 0, int height = 0);

/// Width and height of the PNG at `path` from its IHDR chunk, without decoding it;
/// std::nullopt when the file is missing or not a PNG.
std::optional<std::pair<int, int>> ReadPngSize(const std::string& path);

/// Median of the valid depths of `depth` in metres (a strided sample of the pixels), or
/// std::nullopt when the image has no valid pixel (raw 0 and 65535 are invalid).
std::optional<double> MedianDepthM(const DepthImage& depth);

/// Checks that depth decoded from `path` is usable: throws BadFrameError when it has no valid
/// pixel, or when its median depth is outside [0.1, 20] m, which for an RGB-D sensor means the
/// depth scale is wrong ("depth scale looks wrong: median X m with scale S; pass --depth-scale").
void CheckDepthPlausible(const DepthImage& depth, const std::string& path);

/// Writes `depth.raw` as a 16-bit PNG at `path`. Throws InputError when it cannot be written.
void WriteDepthPng(const std::string& path, const DepthImage& depth);

/// Writes the RGB8 `color` as PNG/JPEG (by extension) at `path`. Throws InputError on failure.
void WriteColorImage(const std::string& path, const ColorImage& color);

}  // namespace strux::io
