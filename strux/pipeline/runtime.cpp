#include "strux/pipeline/runtime.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>

namespace strux::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

/// A bounded blocking FIFO; Close() wakes everyone, Pop() then drains and returns nullopt.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity) {}
  /// False when the queue was closed (the item is dropped).
  bool Push(T item) {
    std::unique_lock<std::mutex> lock(mu_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }
  std::optional<T> Pop() {
    std::unique_lock<std::mutex> lock(mu_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }
  void Close() {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  size_t capacity_;
  std::mutex mu_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool closed_ = false;
};

SemanticResult RunSemantic(Pipeline& pipeline, semantics::Segmenter* segmenter,
                           const RgbdFrame& frame) {
  const auto t0 = Clock::now();
  semantics::LabelMap labels;
  if (segmenter) labels = segmenter->Segment(frame);
  const double segment_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  SemanticResult s = pipeline.ExtractSemantics(frame, labels);
  s.segment_ms = segment_ms;
  return s;
}

}  // namespace

Runtime::Runtime(Pipeline& pipeline, semantics::Segmenter* segmenter,
                 std::vector<ResultSink*> sinks, const RuntimeConfig& config,
                 SkipFramePolicy skip_frame)
    : pipeline_(pipeline),
      segmenter_(segmenter),
      sinks_(std::move(sinks)),
      config_(config),
      keyframes_(pipeline.config().keyframes),
      skip_frame_(std::move(skip_frame)) {
  config_.Validate();
}

std::optional<SemanticResult> Runtime::SemanticOrSkip(const RgbdFrame& frame) {
  try {
    return RunSemantic(pipeline_, segmenter_, frame);
  } catch (const std::exception& e) {
    if (!skip_frame_ || !skip_frame_(frame, e)) throw;
    return std::nullopt;
  }
}

std::optional<FrameResult> Runtime::Step(const RgbdFrame& frame) {
  if (!keyframes_.Update(frame)) return std::nullopt;
  std::optional<SemanticResult> semantic = SemanticOrSkip(frame);
  if (!semantic) {
    ++skipped_;
    return std::nullopt;
  }
  GeometricResult geometric = pipeline_.DetectGeometry(frame);
  FrameResult result = pipeline_.Combine(frame, std::move(geometric), std::move(*semantic));
  for (ResultSink* sink : sinks_) sink->OnResult(frame, result);
  return result;
}

bool Runtime::SpinOnce(FrameSource& source) {
  std::optional<RgbdFrame> frame = source.Next();
  if (!frame) return false;
  Step(*frame);
  return true;
}

size_t Runtime::Spin(FrameSource& source) {
  using FramePtr = std::shared_ptr<const RgbdFrame>;
  const auto depth = static_cast<size_t>(config_.queue_depth);
  BoundedQueue<FramePtr> to_semantic(depth);
  BoundedQueue<std::pair<FramePtr, GeometricResult>> geometry_done(depth);
  // A frame whose segmenter input was bad (skip_frame_) stays in the queue, marked, so the
  // frames of both queues stay paired; it is dropped in order.
  struct SemanticSlot {
    bool skipped = false;
    SemanticResult result;
  };
  BoundedQueue<SemanticSlot> semantic_done(depth);
  std::mutex error_mu;
  std::exception_ptr error;
  auto fail = [&](std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(error_mu);
      if (!error) error = e;
    }
    to_semantic.Close();
    geometry_done.Close();
    semantic_done.Close();
  };

  // Thread 1: reads frames, selects keyframes, runs the geometric estimator.
  std::thread geometry([&] {
    try {
      while (std::optional<RgbdFrame> f = source.Next()) {
        if (!keyframes_.Update(*f)) continue;
        auto frame = std::make_shared<const RgbdFrame>(std::move(*f));
        if (!to_semantic.Push(frame)) break;
        GeometricResult g = pipeline_.DetectGeometry(*frame);
        if (!geometry_done.Push({frame, std::move(g)})) break;
      }
      to_semantic.Close();
      geometry_done.Close();
    } catch (...) {
      fail(std::current_exception());
    }
  });
  // Thread 2: the semantic validator (segmenter + semantic planes), same frame order.
  std::thread semantic([&] {
    try {
      while (std::optional<FramePtr> frame = to_semantic.Pop()) {
        std::optional<SemanticResult> s = SemanticOrSkip(**frame);
        SemanticSlot slot;
        slot.skipped = !s;
        if (s) slot.result = std::move(*s);
        if (!semantic_done.Push(std::move(slot))) break;
      }
      semantic_done.Close();
    } catch (...) {
      fail(std::current_exception());
    }
  });
  // This thread: fusion + validation in order, then the sinks.
  size_t delivered = 0;
  try {
    while (true) {
      auto g = geometry_done.Pop();
      if (!g) break;
      auto s = semantic_done.Pop();
      if (!s) break;
      if (s->skipped) {
        ++skipped_;
        continue;
      }
      FrameResult result = pipeline_.Combine(*g->first, std::move(g->second), std::move(s->result));
      for (ResultSink* sink : sinks_) sink->OnResult(*g->first, result);
      ++delivered;
    }
  } catch (...) {
    fail(std::current_exception());
  }
  geometry.join();
  semantic.join();
  if (error) std::rethrow_exception(error);
  return delivered;
}

}  // namespace strux::pipeline
