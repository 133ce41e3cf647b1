#pragma once
/// \file pnm_bmp.hpp
/// strux's own decoders of binary PGM/PPM (Netpbm P5/P6) and uncompressed BMP. They replace
/// cv::imdecode so that no strux library links OpenCV's imgcodecs, which on Debian pulls in GDAL
/// and ~140 shared objects (100-270 ms of loading at every start) and whose GDAL registration
/// has lock-order problems under threads (image_io.cpp). Internal to io/: image_io.cpp calls
/// them after checking the header size (the same parse as here) against its ImageLimits.
///
/// Samples come out as cv::imdecode(IMREAD_UNCHANGED) returned them, except that colour is in
/// R, G, B order (strux's ColorImage order) instead of OpenCV's B, G, R.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace strux::io {

/// The pixels of a decoded PGM/PPM/BMP file, interleaved, rows top to bottom.
struct StoredImage {
  int width = 0;                    ///< Pixels per row.
  int height = 0;                   ///< Rows.
  int channels = 1;                 ///< 1 (grey) or 3 (R, G, B).
  int bit_depth = 8;                ///< 8: samples in samples8; 16: samples in samples16.
  std::vector<uint8_t> samples8;    ///< width * height * channels samples (bit_depth 8).
  std::vector<uint16_t> samples16;  ///< width * height * channels samples, host byte order.
};

/// Width and height from a PGM/PPM header (P2, P3, P5 or P6: magic, then width, height and
/// maxval as decimal tokens separated by whitespace, '#' comments only where a token may start);
/// std::nullopt when it is not one or is invalid. With `need_payload`, a binary (P5/P6) file
/// must also hold all the pixel bytes its header promises.
std::optional<std::pair<int, int>> PnmHeaderSize(const uint8_t* data, size_t size,
                                                 bool need_payload);

/// Width and height from a BMP header ("BM", then the info header's signed 32-bit width and
/// height at bytes 18 and 22; a negative height is a top-down image); std::nullopt otherwise.
std::optional<std::pair<int, int>> BmpHeaderSize(const uint8_t* data, size_t size);

/// Decodes a binary PGM (P5, 1 channel) or PPM (P6, 3 channels): 8-bit samples for maxval <= 255,
/// else 16-bit samples, read big-endian as the Netpbm spec says. Samples are kept as stored
/// (not rescaled by maxval), as OpenCV does. Throws BadFrameError naming `name` for ASCII P2/P3,
/// an invalid header or a file shorter than its header promises (checked before allocating).
StoredImage DecodePnm(const uint8_t* data, size_t size, const std::string& name);

/// Decodes an uncompressed BMP (BI_RGB; BI_BITFIELDS only with the standard 32-bit masks):
/// 24- and 32-bit to 3 channels (the fourth byte is ignored), 8-bit with a palette to 1 channel
/// when every palette entry is grey (the grey value), else to 3 channels; rows bottom-up
/// (positive height) or top-down (negative height). Throws BadFrameError naming `name` for any
/// other bit depth or compression, an invalid header, or pixel rows beyond the end of the file
/// (checked before allocating).
StoredImage DecodeBmp(const uint8_t* data, size_t size, const std::string& name);

}  // namespace strux::io
