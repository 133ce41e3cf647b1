#pragma once
/// \file seg_noise.hpp
/// Segmentation error model: turns the exact per-pixel classes of a rendered frame into labels
/// "as an imperfect network would give them", with a per-pixel confidence.
///
/// Errors, in order: (1) a global shift of the label map by up to shift_px; (2) wavy eroded /
/// dilated boundaries: within boundary_band_px of a class boundary the label is taken from a
/// neighbour displaced by a smooth noise field; (3) ceiling/wall confusion within
/// ceiling_wall_band_px of the ceiling-wall edge; (4) textureless vertical cupboard faces called
/// wall, per face with probability cabinet_as_wall_prob (decided per second of video, so it is
/// temporally consistent); (5) irregular blobs of a plausible wrong class (Poisson count with mean
/// blobs_per_frame). Confidence (255 = certain) drops toward predicted boundaries and is low
/// inside wrong blobs and confused regions; it is 0 where the label is 0 (nothing seen).

#include <array>
#include <cstdint>
#include <utility>

#include "strux/geometry/config.hpp"
#include "strux/geometry/image.hpp"
#include "synth/ground_truth.hpp"

namespace strux::synth {

/// How wrong the simulated segmentation is.
enum class SegNoiseLevel {
  kNone,    ///< Exact labels of the colour image, confidence 255.
  kLow,     ///< A good network: 1 px shift, thin boundary noise, rare blobs.
  kMedium,  ///< Realistic (default): 2 px shift, 3 px boundary noise, ~1 blob per frame.
  kHigh,    ///< A poor network / domain gap: 4 px shift, wide confusion, frequent blobs.
};

/// Parameters of the error model (see the file comment for their meaning).
struct SegNoiseParams {
  int shift_px = 0;                 ///< Max global label shift, pixels.
  int boundary_band_px = 0;         ///< Boundary displacement amplitude, pixels.
  int ceiling_wall_band_px = 0;     ///< Ceiling/wall confusion band, pixels.
  double cabinet_as_wall_prob = 0;  ///< Probability a cupboard face is called wall.
  double blobs_per_frame = 0;       ///< Mean number of wrong-class blobs per frame.
  int blob_radius_min_px = 10;      ///< Smallest blob radius, pixels.
  int blob_radius_max_px = 40;      ///< Largest blob radius, pixels.
};

/// The parameters of a level.
SegNoiseParams SegNoiseParamsFor(SegNoiseLevel level);

/// Predicted labels and confidence of one frame.
struct SegPrediction {
  Image<uint8_t> label;       ///< NYU40 ids as predicted; 0 where nothing is seen.
  Image<uint8_t> confidence;  ///< 0..255, 255 = certain.
};

/// Simulates a segmentation network on the frame whose colour image shows `color_instance`
/// (RenderedFrame::color_instance). `scene` maps surface ids to classes. `seed` should differ
/// per frame; `time_s` (seconds) keeps per-object confusions consistent over time.
SegPrediction SimulateSegmentation(const GroundTruthScene& scene,
                                   const Image<uint16_t>& color_instance,
                                   const SegNoiseParams& params, uint64_t seed, double time_s);

}  // namespace strux::synth

namespace strux {
template <>
struct EnumNames<synth::SegNoiseLevel> {
  static constexpr std::array<std::pair<synth::SegNoiseLevel, const char*>, 4> kTable{{
      {synth::SegNoiseLevel::kNone, "none"},
      {synth::SegNoiseLevel::kLow, "low"},
      {synth::SegNoiseLevel::kMedium, "medium"},
      {synth::SegNoiseLevel::kHigh, "high"},
  }};
};
}  // namespace strux
