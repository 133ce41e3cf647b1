#pragma once
/// \file runtime.hpp
/// Runs the pipeline over a sequence. The geometric estimator and the semantic validator
/// (segmenter + semantic planes) run in parallel on two threads, pipelined across frames; fusion
/// and validation run in frame order on the calling thread, and results reach the sinks in
/// order. The output is identical to the synchronous Step()/SpinOnce() path. Threads live here
/// only, never in the stages.

#include <cstddef>
#include <exception>
#include <functional>
#include <optional>
#include <stdexcept>
#include <vector>

#include "strux/geometry/frame.hpp"
#include "strux/pipeline/keyframes.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::pipeline {

/// Where frames come from (e.g. a dataset reader). Called from one thread at a time.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame in sequence order, or std::nullopt at the end.
  virtual std::optional<RgbdFrame> Next() = 0;
};

/// Receives results (writers, viewers, metrics). Called on the thread that runs Spin/Step, in
/// frame order, for keyframes only.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  /// One processed keyframe and its result.
  virtual void OnResult(const RgbdFrame& frame, const FrameResult& result) = 0;
};

/// Options of the threaded runtime.
struct RuntimeConfig {
  int queue_depth = 3;  ///< Frames in flight between the stage threads (>= 1).

  void Validate() const {
    if (queue_depth < 1) throw std::invalid_argument("RuntimeConfig: queue_depth must be >= 1");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("queue_depth", self.queue_depth);
  }
};

/// Decides what an exception of the segmenter on `frame` means: true = only this frame's input
/// is bad (e.g. a corrupt label image; the runtime skips the frame and goes on), false = the run
/// fails (the exception is rethrown). Called on the thread that runs the segmenter.
using SkipFramePolicy = std::function<bool(const RgbdFrame& frame, const std::exception& error)>;

/// Drives a Pipeline with an injected Segmenter (nullptr = no segmentation) and result sinks.
/// Does not own them; they must outlive the runtime.
class Runtime {
 public:
  /// Validates `config`. The keyframe rule comes from pipeline.config().keyframes. Without
  /// `skip_frame` every segmenter exception fails the run.
  Runtime(Pipeline& pipeline, semantics::Segmenter* segmenter, std::vector<ResultSink*> sinks,
          const RuntimeConfig& config = {}, SkipFramePolicy skip_frame = {});

  /// Synchronous: processes `frame` on this thread when it is a keyframe, delivers the result to
  /// the sinks and returns it; std::nullopt for a skipped (non-key) frame.
  std::optional<FrameResult> Step(const RgbdFrame& frame);
  /// Synchronous: Step() on the next frame of `source`; false when the source is exhausted.
  bool SpinOnce(FrameSource& source);
  /// Threaded: runs the whole source (geometry and semantics on two threads, pipelined) and
  /// returns the number of keyframes delivered. Rethrows the first exception of any stage.
  size_t Spin(FrameSource& source);
  /// Keyframes skipped so far because `skip_frame` accepted their segmenter's exception.
  size_t skipped() const { return skipped_; }

 private:
  /// The semantic result of `frame`, or std::nullopt when skip_frame_ skips the frame.
  std::optional<SemanticResult> SemanticOrSkip(const RgbdFrame& frame);

  Pipeline& pipeline_;
  semantics::Segmenter* segmenter_;
  std::vector<ResultSink*> sinks_;
  RuntimeConfig config_;
  KeyframeSelector keyframes_;
  SkipFramePolicy skip_frame_;
  size_t skipped_ = 0;
};

}  // namespace strux::pipeline
