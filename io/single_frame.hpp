#pragma once
/// \file single_frame.hpp
/// One RGB-D pair given as two files (`strux detect --color A --depth B`) as a one-frame
/// io::Dataset, with the depth encodings users bring: 16-bit PNG in millimetres, TUM's scale
/// 5000, NYU Depth v2's raw big-endian PGM disparity, SUN RGB-D's rotated bits, or any 16-bit
/// image with a given scale. Also reads fx, fy, cx, cy from an OpenCV YAML/XML calibration file
/// (RTAB-Map's camera_matrix, CAPE's calib_params.xml).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "io/dataset.hpp"
#include "strux/geometry/image.hpp"

namespace strux::io {

/// How a depth file encodes depth.
enum class DepthFormat {
  kAuto,         ///< Guessed from the file (GuessDepthFormat).
  kMillimetres,  ///< "mm": 16-bit, 1 unit = 1 mm (RTAB-Map, CAPE, ScanNet, 7-Scenes).
  kTum,          ///< "tum": 16-bit, 5000 units per metre (TUM RGB-D, ICL-NUIM).
  kNyuPgm,       ///< "nyu-pgm": NYU v2 raw PGM disparity, depth = 351.3 / (1092.5 - raw) m.
  kSun,          ///< "sun": SUN RGB-D, raw bits rotated: mm = (v >> 3) | (v << 13), 16-bit.
  kRaw,          ///< "raw": 16-bit with the units per metre given (--depth-scale).
};

/// The option spelling of `f` ("auto", "mm", "tum", "nyu-pgm", "sun", "raw").
const char* DepthFormatName(DepthFormat f);

/// Parses a --depth-format value; throws std::invalid_argument naming the option and listing
/// the accepted values for anything else.
DepthFormat ParseDepthFormat(const std::string& text);

/// Guesses the format of the raw 16-bit values `raw` read from `path` (a ".pgm" extension means
/// NYU): SUN when 99 % of the valid values have low three bits 0 or 1 (the top bits of
/// millimetres below 16.384 m) and the de-rotated median is a plausible indoor depth; otherwise
/// millimetres or TUM by which reading of the median lies in [0.3, 8] m (indoor RGB-D range).
/// Throws InputError naming `path` and --depth-format when both or neither reading is plausible, or
/// when the image has no valid pixel.
DepthFormat GuessDepthFormat(const std::string& path, const Image<uint16_t>& raw);

/// Decodes the depth file `path` in `format` (kAuto: guessed) into a DepthImage (scale 1000 for
/// the converted NYU and SUN formats). `depth_scale` (units per metre) is required for kRaw and
/// refused (InputError naming --depth-scale) for the other formats, whose scale is fixed.
/// `chosen`, when given, receives the format used. Throws BadFrameError / InputError naming the
/// file for a missing, corrupt or non-16-bit image.
DepthImage ReadDepthAs(const std::string& path, DepthFormat format,
                       std::optional<double> depth_scale, DepthFormat* chosen = nullptr);

/// Reads fx, fy, cx, cy (pixels) from a calibration file: a text file whose first line (after
/// '#' comments) is "fx fy cx cy [width height]" (intrinsics.txt of strux synth), or an OpenCV
/// FileStorage calibration (YAML or XML): the first of camera_matrix (RTAB-Map),
/// IR_intrinsic_params (CAPE: depth is in the IR camera), depth_intrinsic_params, K,
/// RGB_intrinsic_params that is a 3x3 matrix. Throws InputError naming the file when none is
/// found or it cannot be parsed.
Eigen::Vector4d ReadIntrinsicsFile(const std::string& path);

/// What OpenSingleFrame reads.
struct SingleFrameOptions {
  std::string color_path;      ///< Colour image (PNG, JPEG, PPM, ...); "" for none.
  std::string depth_path;      ///< Depth image (required).
  Eigen::Vector4d intrinsics;  ///< fx, fy, cx, cy of the depth image, pixels.
  DepthFormat depth_format = DepthFormat::kAuto;  ///< Encoding of the depth file.
  std::optional<double> depth_scale;              ///< Units per metre, for DepthFormat::kRaw only.
  bool load_color = true;                         ///< Decode the colour image.
  bool check_depth = true;                        ///< Reject depth with an implausible median.
};

/// The pair as a one-frame dataset (decoded and checked once, here): frame 0 with the colour
/// resized to the depth's size when they differ, no pose. Throws InputError / BadFrameError
/// naming the file (and the option to use) for unreadable or undecidable input.
std::unique_ptr<Dataset> OpenSingleFrame(const SingleFrameOptions& options);

}  // namespace strux::io
