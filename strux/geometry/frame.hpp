#pragma once
/// \file frame.hpp
/// One RGB-D frame as handed from a dataset reader to the pipeline.

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"

namespace strux {

/// An RGB-D frame. Colour and depth are registered to the same `camera` (the reader resizes or
/// registers them). The pose, when known, maps camera coordinates to world coordinates.
struct RgbdFrame {
  size_t index = 0;        ///< Index in the sequence, counted from its first frame.
  double timestamp = 0.0;  ///< Seconds (dataset clock).
  std::string color_name;  ///< File name of the colour image (matches label images), or "".
  std::string depth_name;  ///< File name of the depth image, or "".
  ColorImage color;        ///< RGB8; may be empty when a dataset has no colour.
  DepthImage depth;        ///< Raw depth and its scale.
  PinholeCamera camera;    ///< Intrinsics of `depth` (and `color`).
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< Camera-to-world pose, metres.
};

}  // namespace strux
