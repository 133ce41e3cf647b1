#pragma once
/// \file progress.hpp
/// The progress bar of the long-running subcommands (detect, map). Apps-internal.

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include "strux/pipeline/runtime.hpp"

namespace strux::apps {

/// One-line progress bar on stderr (only when stderr is a terminal), advanced by each result,
/// with the warnings of skipped frames on their own lines. Thread-safe: the threaded runtime
/// reads frames (and warns) on another thread than the one that delivers the results.
class Progress final : public pipeline::ResultSink {
 public:
  /// `selected`: the frame indices of the run, in order (must outlive the bar).
  Progress(bool enabled, const std::vector<size_t>& selected)
      : enabled_(enabled), selected_(selected), start_(std::chrono::steady_clock::now()) {}
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult&) override;
  /// Prints `line` (a warning) on its own line, clearing the bar first.
  void Warn(const std::string& line);
  /// Draws the full bar and ends its line.
  void Finish();

 private:
  /// The bar at `done` of the selected frames; at most every 100 ms unless `force`. Needs mu_.
  void Draw(size_t done, bool force);

  std::mutex mu_;
  bool enabled_;
  const std::vector<size_t>& selected_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_{};
  bool shown_ = false;
};

}  // namespace strux::apps
