/// \file components_run.cpp
/// RunComponentsDetect: builds the segmenter and the pipeline, wires the dataset source and the
/// writers to the runtime, runs it and publishes the outputs.
#include "apps/components_run.hpp"

#include <unistd.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "apps/detect_io.hpp"
#include "apps/option_parsing.hpp"
#include "apps/progress.hpp"
#include "io/config_yaml.hpp"
#include "io/overlay.hpp"

namespace strux::apps {

ComponentsRunSummary FinalPaths(ComponentsRunSummary sum, const OutputStaging& staging) {
  for (std::string* p : {&sum.planes_path, &sum.components_path, &sum.config_path})
    *p = staging.Final(*p);
  return sum;
}

void PrintComponentsSummary(const ComponentsRunSummary& sum, const std::string& note) {
  std::printf(
      "strux detect: %zu frames (%zu skipped), %zu walls + %zu floors; median %.2f ms/frame "
      "pipeline without segmenter, %.2f ms segmenter; %.1f frames/s end-to-end -> %s, %s%s\n",
      sum.frames, sum.skipped, sum.walls, sum.floors, sum.median_pipeline_ms, sum.median_segment_ms,
      sum.wall_s > 0 ? sum.frames / sum.wall_s : 0.0, sum.planes_path.c_str(),
      sum.components_path.c_str(), note.c_str());
}

ComponentsRunSummary RunComponentsDetect(const io::Dataset& dataset,
                                         const std::vector<size_t>& selected,
                                         pipeline::PipelineConfig cfg, const SegmenterOptions& o,
                                         const std::string& out_dir, bool quiet,
                                         const std::vector<pipeline::ResultSink*>& extra_sinks) {
  if (o.camera_height_m > 0) cfg.validation.camera_height_m = o.camera_height_m;
  cfg.Validate();
  SegmenterSetup seg = MakeSegmenter(o);
  std::optional<Eigen::Vector3d> gravity =
      o.gravity.empty() ? dataset.GravityWorld() : std::optional(ParseGravity(o.gravity));
  // A dataset's gravity is in the world frame of its poses: not for frames without one.
  pipeline::Pipeline pipe(cfg, seg.class_map, gravity, !o.gravity.empty());
  PlanesSink planes(out_dir);  // creates out_dir
  ComponentsSink components(out_dir, !o.no_masks);
  // The effective configuration, loadable again with --config.
  PendingTextFile config_file(out_dir, "pipeline_config.yaml",
                              "# strux detect --dataset " + dataset.Describe() + " --segmenter " +
                                  o.segmenter + "\n" + io::ConfigToYaml(cfg));
  Progress progress(!quiet && ::isatty(::fileno(stderr)) == 1, selected);
  const auto warn = [&progress](const std::string& w) { progress.Warn(w); };
  DatasetSource source(dataset, selected, warn);
  // DIR/contact.png: thumbnails of an evenly spaced sample of the selected frames, kept as they
  // come (memory bounded by the sample).
  io::OverlaySink contact(out_dir, /*write_overlays=*/false,
                          io::ContactSample(selected, io::OverlayConfig{}.contact_frames));
  std::vector<pipeline::ResultSink*> sinks{&planes, &components, &progress, &contact};
  sinks.insert(sinks.end(), extra_sinks.begin(), extra_sinks.end());
  // A bad label, confidence or instance image skips its frame, as a bad depth image does.
  pipeline::Runtime runtime(pipe, seg.segmenter.get(), sinks, {}, SkipBadFrames(warn));
  const auto t0 = std::chrono::steady_clock::now();
  RunToEnd(runtime, source, o.sync);
  progress.Finish();
  ComponentsRunSummary sum;
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (components.pipeline_ms().empty())
    throw std::runtime_error("no frame of " + dataset.Describe() + " could be processed");
  sum.planes_path = planes.Commit();
  sum.components_path = components.Commit();
  sum.config_path = config_file.Commit();
  contact.WriteContactSheet("strux detect: " + dataset.Describe());
  sum.frames = components.pipeline_ms().size();
  sum.skipped = source.skipped() + runtime.skipped();
  sum.walls = components.walls();
  sum.floors = components.floors();
  sum.median_pipeline_ms = MedianOf(components.pipeline_ms());
  sum.median_segment_ms = MedianOf(components.segment_ms());
  return sum;
}

}  // namespace strux::apps
