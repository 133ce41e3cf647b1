#pragma once
/// \file detect_io.hpp
/// The ends of the pipeline runtime for `strux detect` (and `strux demo`): the frame source that
/// reads a dataset and skips bad frames with a warning, the result sinks that write
/// planes.jsonl, components.jsonl and masks/, the all-or-nothing text file for the effective
/// config, and the loop that runs the runtime threaded or synchronously. Apps-internal.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/dataset.hpp"
#include "io/jsonl_writer.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/pipeline/runtime.hpp"

namespace strux::apps {

/// Reads the selected frames of a dataset in order, skipping bad frames (io::BadFrameError)
/// with a warning. Ends the sequence early once SIGINT or SIGTERM was recorded
/// (apps/run_interrupt.hpp), so the runtime stops after the frames in flight.
class DatasetSource final : public pipeline::FrameSource {
 public:
  /// Receives one warning line (without the newline), on the thread that reads frames.
  using WarningFn = std::function<void(const std::string& line)>;
  /// Reads `indices` of `dataset` (which must outlive the source) in this order. Each skipped
  /// frame gives the line "strux detect: warning: skipping frame I: ERROR" to `warn`, by default
  /// printed on stderr.
  DatasetSource(const io::Dataset& dataset, std::vector<size_t> indices, WarningFn warn = {});
  /// The next readable selected frame, or std::nullopt after the last one (or on a signal).
  std::optional<RgbdFrame> Next() override;
  /// Frames skipped so far.
  size_t skipped() const { return skipped_; }

 private:
  const io::Dataset& dataset_;
  std::vector<size_t> indices_;
  WarningFn warn_;
  size_t next_ = 0;
  size_t skipped_ = 0;
};

/// Writes one planes.jsonl record per result (io::PlanesRecordJson; time_ms = the estimator's
/// time) and keeps those times.
class PlanesSink final : public pipeline::ResultSink {
 public:
  /// Creates `out_dir` and DIR/planes.jsonl.partial (io::JsonlWriter: throws io::InputError
  /// naming the folder or file when that fails).
  explicit PlanesSink(const std::string& out_dir);
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) override;
  /// Publishes DIR/planes.jsonl; returns its path.
  std::string Commit() { return planes_.Commit(); }
  /// DIR/planes.jsonl.
  const std::string& final_path() const { return planes_.final_path(); }
  /// Estimator time of each result so far, milliseconds.
  const std::vector<double>& detect_ms() const { return detect_ms_; }

 private:
  io::JsonlWriter planes_;
  std::vector<double> detect_ms_;
};

/// Writes one components.jsonl record (io::ComponentsRecordJson) and, unless disabled, the
/// component mask DIR/masks/<frame>.png per result, and counts what it wrote.
class ComponentsSink final : public pipeline::ResultSink {
 public:
  /// Creates `out_dir` and DIR/components.jsonl.partial (throws io::InputError naming them).
  ComponentsSink(const std::string& out_dir, bool masks);
  void OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) override;
  /// Publishes DIR/components.jsonl; returns its path.
  std::string Commit() { return components_.Commit(); }
  /// Pipeline time (without the segmenter) of each result so far, milliseconds.
  const std::vector<double>& pipeline_ms() const { return pipeline_ms_; }
  /// Segmenter time of each result so far, milliseconds.
  const std::vector<double>& segment_ms() const { return segment_ms_; }
  size_t walls() const { return walls_; }    ///< Wall components written.
  size_t floors() const { return floors_; }  ///< Floor components written.

 private:
  std::string out_dir_;
  bool masks_;
  io::JsonlWriter components_;
  std::vector<double> pipeline_ms_, segment_ms_;
  size_t walls_ = 0, floors_ = 0;
};

/// A small text output (the effective config) that appears under its final name only when the
/// run succeeds, like planes.jsonl: an io::JsonlWriter file (a stale DIR/NAME is removed, the
/// content goes to DIR/NAME.partial, Commit() renames it, destroying it uncommitted removes it)
/// that holds `text` in place of JSON records.
class PendingTextFile {
 public:
  /// Creates `dir` if needed and writes `text` to DIR/NAME.partial. Throws io::InputError naming
  /// the folder or file when that fails.
  PendingTextFile(const std::string& dir, const std::string& name, const std::string& text);
  /// Renames DIR/NAME.partial to DIR/NAME; returns DIR/NAME. Throws io::InputError on failure.
  std::string Commit() { return file_.Commit(); }

 private:
  io::JsonlWriter file_;
};

/// The runtime's policy for a segmenter exception (pipeline::SkipFramePolicy): an
/// io::BadFrameError (a missing, corrupt or mis-sized label, confidence or instance image) skips
/// the frame with the warning "strux detect: warning: skipping frame I: ERROR" to `warn`, as
/// DatasetSource does for a bad depth frame; any other exception fails the run.
pipeline::SkipFramePolicy SkipBadFrames(DatasetSource::WarningFn warn);

/// Runs `runtime` over the whole `source`: threaded (Runtime::Spin), or on this thread
/// (Runtime::SpinOnce until the end) when `sync`. The output is the same. Throws Interrupted
/// (apps/run_interrupt.hpp) when a signal ended the source early.
void RunToEnd(pipeline::Runtime& runtime, pipeline::FrameSource& source, bool sync);

/// The median of `v` (the upper one for an even size); 0 for an empty `v`.
double MedianOf(std::vector<double> v);

}  // namespace strux::apps
