/// \file slam_run.cpp
/// RunSlam: the SLAM runtime over a dataset and its three text outputs.
#include "apps/slam_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "apps/config_loading.hpp"
#include "apps/detect_io.hpp"
#include "apps/progress.hpp"
#include "apps/run_interrupt.hpp"
#include "io/config_yaml.hpp"
#include "io/errors.hpp"
#include "io/trajectory.hpp"

namespace strux::apps {
namespace {

std::string TrajectoryText(const std::vector<pipeline::SlamPose>& poses) {
  std::string text = "# strux slam: timestamp tx ty tz qx qy qz qw (camera to world, metres)\n";
  for (const pipeline::SlamPose& p : poses)
    text += io::TumTrajectoryLine(p.timestamp, p.T_world_camera);
  return text;
}

std::string KeyframesText(const slam::SlamMap& map) {
  std::string text = "# keyframe frame timestamp tx ty tz qx qy qz qw points planes\n";
  for (const slam::Keyframe& kf : map.keyframes()) {
    if (kf.bad) continue;
    text += std::to_string(kf.id) + " " + std::to_string(kf.frame_index) + " " +
            io::TumTrajectoryLine(kf.timestamp, kf.T_world_camera);
    text.pop_back();
    text += " " + std::to_string(map.TrackedPoints(kf.id)) + " " +
            std::to_string(kf.planes.size()) + "\n";
  }
  return text;
}

std::string TrackingLine(const pipeline::SlamFrameReport& r) {
  char line[256];
  std::snprintf(line, sizeof(line), "%zu %.6f %s %d %d %d %d %.3f %.3f\n", r.frame_index,
                r.timestamp, slam::TrackingStateName(r.state), r.keypoints, r.matches, r.inliers,
                r.keyframe ? 1 : 0, r.features_ms, r.tracking_ms);
  return line;
}

/// Counts and medians of the per-frame reports into `sum`.
void Summarise(const std::vector<pipeline::SlamFrameReport>& reports,
               const pipeline::SlamRuntime& rt, SlamRunSummary& sum) {
  std::vector<double> features, tracking, frame;
  for (const auto& r : reports) {
    sum.tracked += r.T_world_camera.has_value();
    sum.lost += r.state == slam::TrackingState::kLost;
    sum.relocalised += r.state == slam::TrackingState::kRelocalised;
    features.push_back(r.features_ms);
    tracking.push_back(r.tracking_ms);
    frame.push_back(r.features_ms + r.tracking_ms);
  }
  sum.median_features_ms = MedianOf(features);
  sum.median_tracking_ms = MedianOf(tracking);
  sum.median_frame_ms = MedianOf(frame);
  sum.median_components_ms = MedianOf(rt.mapping_stats().components_ms);
  sum.median_local_ba_ms = MedianOf(rt.mapping_stats().ba_ms);
  sum.global_ba_ms = rt.mapping_stats().global_ba_ms;
  for (const slam::Keyframe& kf : rt.map().keyframes()) sum.keyframes += !kf.bad;
  sum.map_points = rt.map().GoodPoints();
  for (const slam::PlaneLandmark& p : rt.map().planes()) sum.plane_landmarks += p.sightings > 0;
  sum.loops = static_cast<size_t>(rt.mapping_stats().loops);
}

/// The per-frame pipeline's result on keyframe `f`; a bad label, confidence or instance image
/// (io::BadFrameError) gives a result without planes and a warning, as the detect runs skip it.
pipeline::FrameResult KeyframeComponents(pipeline::Pipeline& pipe, semantics::Segmenter* segmenter,
                                         const RgbdFrame& f,
                                         const std::function<void(const std::string&)>& warn) {
  semantics::LabelMap labels;
  if (segmenter != nullptr) {
    try {
      labels = segmenter->Segment(f);
    } catch (const io::BadFrameError& e) {
      warn("strux slam: warning: no walls or floors from keyframe " + std::to_string(f.index) +
           ": " + e.what());
      pipeline::FrameResult empty;
      empty.frame_index = f.index;
      empty.timestamp = f.timestamp;
      empty.T_world_camera = f.T_world_camera;
      empty.width = f.depth.width();
      empty.height = f.depth.height();
      return empty;
    }
  }
  return pipe.ProcessFrame(f, labels);
}

}  // namespace

SlamConfigs LoadSlamConfigs(const std::string& path) {
  SlamConfigs cfg;
  if (path.empty()) return cfg;
  YAML::Node root = io::LoadYamlFile(path);
  if (!root.IsMap()) {
    cfg.pipeline = LoadPipelineConfig(path);
    return cfg;
  }
  YAML::Node rest(YAML::NodeType::Map);
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "slam") {
      cfg.slam = io::ConfigFromYaml<pipeline::SlamConfig>(kv.second, path, "slam");
    } else if (key == "orb") {
      cfg.orb = io::ConfigFromYaml<orb::OrbConfig>(kv.second, path, "orb");
    } else {
      rest[key] = kv.second;
    }
  }
  cfg.pipeline = io::ConfigFromYaml<pipeline::PipelineConfig>(rest, path);
  return cfg;
}

SlamRunSummary RunSlam(const io::Dataset& dataset, const std::vector<size_t>& selected,
                       SlamConfigs cfg, const SegmenterOptions& seg_options,
                       const SlamRunOptions& run, const std::string& out_dir) {
  cfg.slam.local_mapping.constraints.enabled = run.constraints;
  cfg.slam.Validate();
  cfg.orb.Validate();
  SegmenterSetup seg = MakeSegmenter(seg_options);
  // The SLAM's world is its own (the first keyframe's camera): no dataset gravity applies.
  pipeline::Pipeline pipe(cfg.pipeline, seg.class_map, std::nullopt, false);
  const SensorConfig sensor = cfg.pipeline.sensor;
  const orb::OrbConfig orb_cfg = cfg.orb;
  auto features = [orb_cfg, sensor](const RgbdFrame& f) {
    return orb::ExtractOrbFeatures(f, orb_cfg, sensor);
  };
  // Declared before the runtime: the mapping thread warns through it until the runtime ends.
  Progress progress(!run.quiet, selected);
  const auto warn = [&progress](const std::string& line) { progress.Warn(line); };
  auto components = [&pipe, &seg, warn](const RgbdFrame& f) {
    return KeyframeComponents(pipe, seg.segmenter.get(), f, warn);
  };
  pipeline::SlamRuntime rt(cfg.slam, sensor, cfg.pipeline.map, features, components, !run.sync);
  DatasetSource source(dataset, selected, warn);
  std::vector<pipeline::SlamFrameReport> reports;
  std::string tracking =
      "# frame timestamp state keypoints matches inliers keyframe "
      "features_ms tracking_ms\n";
  const auto t0 = std::chrono::steady_clock::now();
  while (auto frame = source.Next()) {
    reports.push_back(rt.Step(*frame));
    tracking += TrackingLine(reports.back());
    progress.OnResult(*frame, {});
  }
  ThrowIfInterrupted();  // before the global bundle adjustment
  rt.Finish();
  progress.Finish();
  SlamRunSummary sum;
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.frames = reports.size();
  sum.skipped = source.skipped();
  Summarise(reports, rt, sum);
  if (sum.tracked == 0)
    throw std::runtime_error(
        "strux slam: no frame could be tracked (" + std::to_string(sum.frames) + " frames read, " +
        std::to_string(sum.skipped) + " skipped): the frames need colour, depth and texture");
  PendingTextFile trajectory(out_dir, "trajectory.txt", TrajectoryText(rt.Trajectory()));
  PendingTextFile keyframes(out_dir, "keyframes.txt", KeyframesText(rt.map()));
  PendingTextFile tracking_file(out_dir, "tracking.txt", tracking);
  sum.trajectory_path = trajectory.Commit();
  sum.keyframes_path = keyframes.Commit();
  sum.tracking_path = tracking_file.Commit();
  return sum;
}

SlamRunSummary FinalPaths(SlamRunSummary sum, const OutputStaging& staging) {
  for (std::string* p : {&sum.trajectory_path, &sum.keyframes_path, &sum.tracking_path})
    *p = staging.Final(*p);
  return sum;
}

void PrintSlamSummary(const SlamRunSummary& s, const std::string& note) {
  std::printf(
      "strux slam: %zu frames (%zu skipped), %zu tracked (%.1f %%), %zu lost, %zu relocalised; "
      "%zu keyframes, %zu map points, %zu plane landmarks, %zu loops closed\n",
      s.frames, s.skipped, s.tracked, s.frames ? 100.0 * s.tracked / s.frames : 0.0, s.lost,
      s.relocalised, s.keyframes, s.map_points, s.plane_landmarks, s.loops);
  std::printf(
      "  median ms/frame: features %.2f, tracking %.2f, total %.2f (%.1f fps); per keyframe: "
      "components %.2f, local BA %.2f; global BA %.0f ms; wall %.1f s\n",
      s.median_features_ms, s.median_tracking_ms, s.median_frame_ms,
      s.median_frame_ms > 0 ? 1000.0 / s.median_frame_ms : 0.0, s.median_components_ms,
      s.median_local_ba_ms, s.global_ba_ms, s.wall_s);
  std::printf("  wrote %s, %s, %s%s\n", s.trajectory_path.c_str(), s.keyframes_path.c_str(),
              s.tracking_path.c_str(), note.c_str());
}

}  // namespace strux::apps
