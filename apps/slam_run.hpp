#pragma once
/// \file slam_run.hpp
/// The run of `strux slam`: the SLAM runtime (strux/pipeline/slam_runtime.hpp) over the selected
/// frames of a dataset with ORB features (backends/orb) and the per-frame pipeline's building
/// components, writing DIR/trajectory.txt, DIR/keyframes.txt and DIR/tracking.txt (each under
/// its final name only on success), then the building map and scene graph on the estimated
/// poses (apps/map_run.hpp). Apps-internal.

#include <cstddef>
#include <string>
#include <vector>

#include "apps/output_staging.hpp"
#include "apps/segmenter_factory.hpp"
#include "backends/orb/orb_extractor.hpp"
#include "io/dataset.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/pipeline/slam_runtime.hpp"

namespace strux::apps {

/// The configs a `strux slam --config YAML` file holds: the pipeline's sections, `slam:` and
/// `orb:`.
struct SlamConfigs {
  pipeline::PipelineConfig pipeline;  ///< Per-frame components (keyframes) and the map.
  pipeline::SlamConfig slam;          ///< Tracking, local mapping, constraints.
  orb::OrbConfig orb;                 ///< Features.
};

/// Reads `path` ("" gives the defaults): top-level keys `slam` and `orb` are the SLAM's, the rest
/// the pipeline's (as for `strux detect --config`). Throws io::InputError naming the file and key.
SlamConfigs LoadSlamConfigs(const std::string& path);

/// What RunSlam did.
struct SlamRunSummary {
  size_t frames = 0;           ///< Frames read.
  size_t skipped = 0;          ///< Unreadable frames skipped.
  size_t tracked = 0;          ///< Frames with a pose.
  size_t lost = 0;             ///< Frames in state lost.
  size_t relocalised = 0;      ///< Frames relocalised.
  size_t keyframes = 0;        ///< Keyframes.
  size_t map_points = 0;       ///< Good map points at the end.
  size_t plane_landmarks = 0;  ///< Plane landmarks with sightings.
  size_t loops = 0;            ///< Loops closed.
  double median_features_ms = 0, median_tracking_ms = 0, median_frame_ms = 0;  ///< Per frame.
  double median_components_ms = 0, median_local_ba_ms = 0;                     ///< Per keyframe.
  double global_ba_ms = 0;  ///< Global bundle adjustment.
  double wall_s = 0;        ///< Wall-clock time of tracking + mapping, seconds.
  std::string trajectory_path, keyframes_path, tracking_path;  ///< Files written.
};

/// Options of RunSlam beyond the configs.
struct SlamRunOptions {
  bool constraints = true;  ///< --constraints on|off.
  bool sync = false;        ///< Local mapping inline (deterministic) instead of on a thread.
  bool quiet = false;       ///< No progress bar.
};

/// Runs the SLAM over `selected` frames of `dataset` and writes the three files into `out_dir`
/// (the command's staging folder, apps/output_staging.hpp). A keyframe whose label image is bad
/// gives no walls or floors and a warning. Throws when no frame could be tracked or an output
/// cannot be written, and Interrupted (apps/run_interrupt.hpp) after a signal.
SlamRunSummary RunSlam(const io::Dataset& dataset, const std::vector<size_t>& selected,
                       SlamConfigs cfg, const SegmenterOptions& seg, const SlamRunOptions& run,
                       const std::string& out_dir);

/// `sum` with its file paths in `staging`'s folder replaced by their final paths.
SlamRunSummary FinalPaths(SlamRunSummary sum, const OutputStaging& staging);

/// Prints the summary of `strux slam` on stdout; `note` (e.g. CommitReport::Describe()) ends the
/// files line.
void PrintSlamSummary(const SlamRunSummary& sum, const std::string& note = "");

}  // namespace strux::apps
