#pragma once
/// \file overlay.hpp
/// Pictures of what the pipeline found in a frame (`strux detect --overlay`, DIR/contact.png):
/// the colour image with each building component filled in its class colour
/// (scene_graph::ClassColor, as map.ply and the viewer) and labelled with its id, the rejected
/// planes outlined with their reason, and a legend; and a contact sheet of a sample of frames.
/// Drawn with OpenCV (which stays inside io/); callers see strux types only.

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/image.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/pipeline/runtime.hpp"

namespace strux::io {

/// How overlays and the contact sheet are drawn.
struct OverlayConfig {
  double fill_alpha = 0.5;       ///< Weight of the class colour over a component's pixels.
  int thumbnail_width_px = 320;  ///< Width of each contact-sheet thumbnail.
  int contact_columns = 4;       ///< Thumbnails per contact-sheet row.
  size_t contact_frames = 16;    ///< Frames sampled for the contact sheet (at most).

  /// Throws std::invalid_argument naming the bad field.
  void Validate() const {
    if (!(fill_alpha > 0.0 && fill_alpha <= 1.0))
      throw std::invalid_argument("OverlayConfig: fill_alpha must be in (0, 1]");
    if (thumbnail_width_px < 64 || contact_columns < 1 || contact_frames < 1)
      throw std::invalid_argument(
          "OverlayConfig: thumbnail_width_px >= 64, contact_columns and contact_frames >= 1");
  }
};

/// The overlay of `result` on `frame` (RGB8, result.width x result.height): the colour image
/// (resized when its size differs; a grey rendering of the depth when the frame has none), each
/// component's pixels (pipeline::ComponentMask) blended with its class colour at
/// config.fill_alpha and outlined, its id and label ("3 wall") at an interior point, each
/// rejected plane's inliers outlined in magenta with its reason, and a legend with the frame
/// index and counts. Text is Hershey simplex on a dark box, legible at 100 %.
ColorImage RenderOverlay(const RgbdFrame& frame, const pipeline::FrameResult& result,
                         const OverlayConfig& config = {});

/// Up to `count` of the `selected` frame indices, evenly spaced and including the first and the
/// last, in order.
std::vector<size_t> ContactSample(const std::vector<size_t>& selected, size_t count);

/// A grid of `thumbnails` (frame index, image; all images RGB8 of any size, scaled to
/// config.thumbnail_width_px wide), config.contact_columns per row, each captioned "frame N",
/// under a title line. Throws std::invalid_argument when `thumbnails` is empty.
ColorImage ContactSheet(const std::vector<std::pair<size_t, ColorImage>>& thumbnails,
                        const std::string& title, const OverlayConfig& config = {});

/// The result sink of the pictures: for each result, renders the overlay when it is wanted and
/// writes it to DIR/overlay/<frame>.png (`write_overlays`), and keeps a thumbnail of the frames
/// in `contact_frames` (only those: memory is bounded by the sample, not the run).
class OverlaySink final : public pipeline::ResultSink {
 public:
  /// Creates DIR/overlay/ when `write_overlays` (throws InputError naming it when that fails).
  OverlaySink(std::string out_dir, bool write_overlays, std::vector<size_t> contact_frames,
              OverlayConfig config = {});
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) override;
  /// Writes the contact sheet of the kept thumbnails to DIR/contact.png (atomically) and
  /// returns its path; std::nullopt (nothing written) when no sampled frame was processed.
  /// Throws InputError naming the file when it cannot be written.
  std::optional<std::string> WriteContactSheet(const std::string& title) const;
  size_t overlays_written() const { return overlays_written_; }  ///< Overlay PNGs written.

 private:
  std::string out_dir_;
  bool write_overlays_;
  std::vector<size_t> contact_frames_;  // sorted
  OverlayConfig config_;
  std::vector<std::pair<size_t, ColorImage>> thumbnails_;
  size_t overlays_written_ = 0;
};

/// DIR/overlay/<frame>.png, the path of a frame's overlay (frame index zero-padded to 6 digits,
/// as the masks).
std::string OverlayPath(const std::string& out_dir, size_t frame_index);

}  // namespace strux::io
