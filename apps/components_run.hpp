#pragma once
/// \file components_run.hpp
/// The components run of `strux detect --segmenter ...` (and `strux demo`): the whole pipeline
/// on the pipeline runtime over the selected frames of a dataset, writing DIR/planes.jsonl,
/// DIR/components.jsonl, DIR/masks/ and DIR/pipeline_config.yaml. The commands give it their
/// staging folder (apps/output_staging.hpp) as DIR. Apps-internal.

#include <cstddef>
#include <string>
#include <vector>

#include "apps/output_staging.hpp"
#include "apps/segmenter_factory.hpp"
#include "io/dataset.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/pipeline/runtime.hpp"

namespace strux::apps {

/// What RunComponentsDetect did.
struct ComponentsRunSummary {
  size_t frames = 0;                ///< Keyframes processed.
  size_t skipped = 0;               ///< Unreadable frames skipped.
  size_t walls = 0, floors = 0;     ///< Components written.
  double wall_s = 0.0;              ///< Wall-clock time of the run, seconds.
  double median_pipeline_ms = 0.0;  ///< Median per frame, without the segmenter.
  double median_segment_ms = 0.0;   ///< Median segmenter time per frame.
  std::string planes_path, components_path, config_path;  ///< Files written.
};

/// Runs the whole pipeline over the `selected` frames of `dataset` (the runtime: geometry and
/// semantics on two threads unless o.sync; bad frames skipped with a warning) and writes
/// DIR/planes.jsonl, DIR/components.jsonl, DIR/masks/ (unless o.no_masks) and
/// DIR/pipeline_config.yaml, all under their final names only on success. `cfg` is the
/// effective config before the command-line overrides in `o` (--camera-height). `extra_sinks`
/// also receive every result, in frame order (the demo scores them, the map maps them). Shows a
/// progress bar on a terminal unless `quiet`. Throws for bad options (MakeSegmenter, --gravity),
/// when an output cannot be written, and when no frame could be processed.
ComponentsRunSummary RunComponentsDetect(
    const io::Dataset& dataset, const std::vector<size_t>& selected, pipeline::PipelineConfig cfg,
    const SegmenterOptions& o, const std::string& out_dir, bool quiet,
    const std::vector<pipeline::ResultSink*>& extra_sinks = {});

/// `sum` with its file paths in `staging`'s folder replaced by their final paths.
ComponentsRunSummary FinalPaths(ComponentsRunSummary sum, const OutputStaging& staging);

/// Prints the one-line summary of `strux detect --segmenter ...` on stdout; `note` (e.g.
/// CommitReport::Describe()) ends the line.
void PrintComponentsSummary(const ComponentsRunSummary& sum, const std::string& note = "");

}  // namespace strux::apps
