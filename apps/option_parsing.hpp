#pragma once
/// \file option_parsing.hpp
/// Parsers of the text options of `strux detect` and `strux map` (--frames, --intrinsics,
/// --gravity), each throwing std::runtime_error naming the option and the bad text, and the
/// dataset options both commands share. Apps-internal.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "io/dataset.hpp"

namespace strux::apps {

/// Largest --stride accepted (a million frames is over nine hours at 30 Hz).
inline constexpr size_t kMaxStride = 1000000;

/// CLI11 check of an option's text: a decimal integer in [lo, hi]. Its message, after CLI11's
/// "--option: ", is "must be an integer in LO..HI (got 'TEXT')".
CLI::Validator IntegerInRange(long long lo, long long hi);

/// CLI11 check of an option's text: a finite number > lo ("must be a finite number > LO (got
/// 'TEXT')"); rejects nan and inf, which CLI11's own range checks let through.
CLI::Validator FiniteAbove(double lo);

/// The dataset options of `strux detect` and `strux map`.
struct DatasetCliOptions {
  std::string dataset;       ///< --dataset KIND:DIR.
  std::string frames;        ///< --frames A:B.
  size_t stride = 1;         ///< --stride K.
  std::string intrinsics;    ///< --intrinsics fx,fy,cx,cy.
  double depth_scale = 0.0;  ///< --depth-scale S (0: the dataset's).
};

/// Adds --dataset (required), --frames, --stride, --intrinsics and --depth-scale to `sub`,
/// stored into `o` (which must outlive parsing).
void AddDatasetOptions(CLI::App* sub, DatasetCliOptions& o);

/// The reader options of `o` (intrinsics and depth-scale overrides; colour decoded only when
/// `load_color`). Throws std::runtime_error naming the option for a bad --intrinsics.
io::DatasetOptions ReaderOptions(const DatasetCliOptions& o, bool load_color);

/// The frame indices --frames and --stride select from a dataset of `size` frames.
std::vector<size_t> SelectFrames(const DatasetCliOptions& o, size_t size);

/// Parses a comma-separated list of finite numbers given to `option` (e.g. "--gravity");
/// throws std::runtime_error naming the option and the bad token.
std::vector<double> ParseNumberList(const std::string& option, const std::string& text);

/// Parses --gravity "x,y,z" into a unit vector; throws std::runtime_error naming the option for
/// anything but three numbers or for the zero vector.
Eigen::Vector3d ParseGravity(const std::string& text);

/// Parses --intrinsics "fx,fy,cx,cy" (pixels); throws std::runtime_error naming the option
/// unless it is exactly four numbers with fx, fy >= 1 and cx, cy >= 0.
Eigen::Vector4d ParseIntrinsics(const std::string& text);

/// The half-open frame range [first, last) of --frames "A:B", "A:", ":B" or ":" (B clipped to
/// `size`); an empty text selects all `size` frames. Throws std::runtime_error naming the option
/// for a malformed text or a range that selects no frame.
std::pair<size_t, size_t> ParseFrameRange(const std::string& text, size_t size);

}  // namespace strux::apps
