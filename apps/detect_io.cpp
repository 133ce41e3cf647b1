/// \file detect_io.cpp
/// DatasetSource, the planes/components sinks, PendingTextFile, SkipBadFrames, RunToEnd and
/// MedianOf.
#include "apps/detect_io.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <utility>

#include "apps/run_interrupt.hpp"
#include "io/components_writer.hpp"

namespace strux::apps {

DatasetSource::DatasetSource(const io::Dataset& dataset, std::vector<size_t> indices,
                             WarningFn warn)
    : dataset_(dataset), indices_(std::move(indices)), warn_(std::move(warn)) {
  if (!warn_) warn_ = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

std::optional<RgbdFrame> DatasetSource::Next() {
  while (next_ < indices_.size() && InterruptSignal() == 0) {
    const size_t i = indices_[next_++];
    try {
      return dataset_.Read(i);
    } catch (const io::BadFrameError& e) {
      warn_("strux detect: warning: skipping frame " + std::to_string(i) + ": " + e.what());
      ++skipped_;
    }
  }
  return std::nullopt;
}

PlanesSink::PlanesSink(const std::string& out_dir) : planes_(out_dir, "planes.jsonl") {}

void PlanesSink::OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) {
  io::PlanesRecord rec;
  rec.frame = frame.index;
  rec.timestamp = frame.timestamp;
  rec.time_ms = result.timings.detect_ms;
  rec.planes = &result.planes;
  rec.T_world_camera = frame.T_world_camera;
  planes_.Write(io::PlanesRecordJson(rec));
  detect_ms_.push_back(result.timings.detect_ms);
}

ComponentsSink::ComponentsSink(const std::string& out_dir, bool masks)
    : out_dir_(out_dir), masks_(masks), components_(out_dir, "components.jsonl") {}

void ComponentsSink::OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) {
  components_.Write(io::ComponentsRecordJson(result));
  if (masks_) {
    io::WriteComponentMask(io::ComponentMaskPath(out_dir_, frame.index), io::ComponentMask(result));
  }
  pipeline_ms_.push_back(result.timings.PipelineMs());
  segment_ms_.push_back(result.timings.segment_ms);
  for (const auto& c : result.components)
    (c.label == semantics::SemanticClass::kWall ? walls_ : floors_)++;
}

PendingTextFile::PendingTextFile(const std::string& dir, const std::string& name,
                                 const std::string& text)
    : file_(dir, name) {
  // The writer holds DIR/NAME.partial open, empty, and adds nothing before Commit() (no
  // Write()); the text goes in through a second stream, closed before the rename.
  std::ofstream out(file_.partial_path(), std::ios::out | std::ios::app);
  out << text;
  out.close();
  if (!out) throw io::InputError(file_.partial_path(), "cannot write");
}

pipeline::SkipFramePolicy SkipBadFrames(DatasetSource::WarningFn warn) {
  return [warn = std::move(warn)](const RgbdFrame& frame, const std::exception& error) {
    if (dynamic_cast<const io::BadFrameError*>(&error) == nullptr) return false;
    warn("strux detect: warning: skipping frame " + std::to_string(frame.index) + ": " +
         error.what());
    return true;
  };
}

void RunToEnd(pipeline::Runtime& runtime, pipeline::FrameSource& source, bool sync) {
  if (sync) {
    while (runtime.SpinOnce(source)) {
    }
  } else {
    runtime.Spin(source);
  }
  ThrowIfInterrupted();
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace strux::apps
