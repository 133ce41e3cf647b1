#pragma once
/// \file component_mask.hpp
/// The pixels of a frame's building components as one raster: what the mask writer saves and
/// what the SLAM uses to tie keypoints to the components they lie on.

#include "strux/geometry/image.hpp"
#include "strux/pipeline/pipeline.hpp"

namespace strux::pipeline {

/// Component index + 1 per pixel (0 = no component): the union of the inlier pixels of each
/// component's geometric planes and its completed pixels, each filling the inlier_stride_px
/// square it was sampled from. Size result.width x result.height.
Image<uint16_t> ComponentMask(const FrameResult& result);

}  // namespace strux::pipeline
