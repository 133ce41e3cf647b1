#pragma once
/// \file option_parsing.hpp
/// Parsers of the text options of `strux detect` (--frames, --intrinsics, --gravity). Each
/// throws std::runtime_error naming the option and the bad text. Apps-internal.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace strux::apps {

/// Parses a comma-separated list of finite numbers given to `option` (e.g. "--gravity");
/// throws std::runtime_error naming the option and the bad token.
std::vector<double> ParseNumberList(const std::string& option, const std::string& text);

/// Parses --gravity "x,y,z" into a unit vector; throws std::runtime_error naming the option for
/// anything but three numbers or for the zero vector.
Eigen::Vector3d ParseGravity(const std::string& text);

/// Parses --intrinsics "fx,fy,cx,cy" (pixels); throws std::runtime_error naming the option
/// unless it is exactly four numbers.
Eigen::Vector4d ParseIntrinsics(const std::string& text);

/// The half-open frame range [first, last) of --frames "A:B", "A:", ":B" or ":" (B clipped to
/// `size`); an empty text selects all `size` frames. Throws std::runtime_error naming the option
/// for a malformed text or a range that selects no frame.
std::pair<size_t, size_t> ParseFrameRange(const std::string& text, size_t size);

}  // namespace strux::apps
