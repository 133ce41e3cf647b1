/// strux eval: metrics against ground truth. `strux eval frames --gt DIR --pred OUT`: frame-level
/// precision / recall / F1 of the building components of `strux detect --segmenter ...` against a
/// strux synth sequence, as in the paper's Table III. `strux eval floor --dataset SPEC --pred OUT`:
/// per frame, is the reference floor among the planes / floor components of a run.
/// `strux eval ate --gt GT --est trajectory.txt`: ATE / RPE / tracked share of a SLAM trajectory
/// against a TUM trajectory or a 7-Scenes pose folder (eval/trajectory_eval.hpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.hpp"

#ifdef STRUX_HAS_EVAL
#include "eval/eval_plot.hpp"
#include "eval/floor_eval.hpp"
#include "eval/synth_eval.hpp"
#include "eval/trajectory_eval.hpp"
#include "eval/trajectory_plot.hpp"
#include "io/scene_graph_io.hpp"  // WriteFileAtomically
#include "io/trajectory.hpp"
#endif
#include "eval/map_eval.hpp"  // header-only config

namespace strux::apps {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::vector<std::string> gt;
  std::vector<std::string> pred;
  std::string csv;
  std::string json;
  std::string plot_dir;  // --plot DIR: per_class.png and timeline.png
  double angle_tol_deg = 10.0;
  double offset_tol_m = 0.10;
  double min_coverage = 0.30;
  int min_pixels = 1000;
  double min_fraction = 0.01;
};

struct MapEvalOptions {
  std::vector<std::string> gt;
  std::vector<std::string> pred;
  std::string json;
  eval::MapEvalConfig config;  // the tolerances, bound to their options
};

struct FloorOptions {
  std::vector<std::string> dataset;
  std::vector<std::string> pred;
  std::string json;
  std::string reference = "auto";
  double angle_tol_deg = 2.0;
  double offset_tol_m = 0.03;
  double min_visible_fraction = 3000.0 / 307200.0;
  int block = 100;
  int max_fit_frames = 200;
  int fit_block = 0;
  double frame_refit_band_m = 0.0;
};

#ifdef STRUX_HAS_EVAL
struct AteOptions {
  std::string gt;
  std::string est;
  std::string json;
  std::string plot;
  eval::TrajectoryEvalConfig config;
};

/// (gt, pred) pairs: given pairwise, or one folder of sequences each (GT/<name>/scene.json with
/// PRED/<name>/components.jsonl).
std::vector<std::pair<std::string, std::string>> Pairs(const std::vector<std::string>& gt,
                                                       const std::vector<std::string>& pred) {
  if (gt.size() != pred.size())
    throw std::runtime_error("give --gt and --pred the same number of times");
  std::vector<std::pair<std::string, std::string>> out;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (fs::exists(fs::path(gt[i]) / "scene.json")) {
      out.emplace_back(gt[i], pred[i]);
      continue;
    }
    if (!fs::is_directory(gt[i])) throw std::runtime_error(gt[i] + ": no such ground-truth folder");
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(gt[i]))
      if (fs::exists(e.path() / "scene.json")) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    if (names.empty())
      throw std::runtime_error(gt[i] + ": neither scene.json nor sequence folders with one");
    for (const auto& n : names)
      out.emplace_back((fs::path(gt[i]) / n).string(), (fs::path(pred[i]) / n).string());
  }
  return out;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot write");
}

void RunEvalFrames(const EvalOptions& o) {
  eval::FrameEvalConfig cfg;
  cfg.angle_tol_deg = o.angle_tol_deg;
  cfg.offset_tol_m = o.offset_tol_m;
  cfg.min_coverage = o.min_coverage;
  cfg.min_visible_pixels = o.min_pixels;
  cfg.min_visible_fraction = o.min_fraction;
  cfg.Validate();
  std::vector<eval::SequenceResult> results;
  for (const auto& [gt, pred] : Pairs(o.gt, o.pred)) {
    results.push_back(eval::EvaluateSynthSequence(gt, pred, cfg));
    if (results.back().sequence.empty()) results.back().sequence = fs::path(gt).filename().string();
  }
  std::fputs(eval::FormatTable(results).c_str(), stdout);
  if (!o.csv.empty()) WriteText(o.csv, eval::FormatCsv(results));
  if (!o.json.empty()) WriteText(o.json, eval::FormatJson(results));
  if (!o.plot_dir.empty()) {
    for (const std::string& path : eval::WriteFramePlots(results, o.plot_dir))
      std::printf("wrote %s\n", path.c_str());
  }
}

void RunEvalMap(const MapEvalOptions& o) {
  o.config.Validate();
  std::vector<eval::MapSequenceResult> results;
  for (const auto& [gt, pred] : Pairs(o.gt, o.pred))
    results.push_back(eval::EvaluateMapSequence(gt, pred, o.config));
  std::fputs(eval::FormatMapTable(results).c_str(), stdout);
  if (!o.json.empty()) WriteText(o.json, eval::FormatMapJson(results));
}

void RunEvalFloor(const FloorOptions& o) {
  if (o.dataset.size() != o.pred.size())
    throw std::runtime_error("give --dataset and --pred the same number of times");
  eval::FloorEvalConfig cfg;
  cfg.angle_tol_deg = o.angle_tol_deg;
  cfg.offset_tol_m = o.offset_tol_m;
  cfg.min_visible_fraction = o.min_visible_fraction;
  cfg.block_frames = o.block;
  cfg.max_fit_frames = o.max_fit_frames;
  cfg.fit_block_frames = o.fit_block;
  cfg.frame_refit_band_m = o.frame_refit_band_m;
  cfg.reference = FromString<eval::FloorReference>(o.reference);
  cfg.Validate();
  std::vector<eval::FloorSequenceResult> results;
  for (size_t i = 0; i < o.dataset.size(); ++i)
    results.push_back(eval::EvaluateFloorSequence(o.dataset[i], o.pred[i], cfg));
  std::fputs(eval::FormatFloorTable(results, cfg).c_str(), stdout);
  if (!o.json.empty()) WriteText(o.json, eval::FormatFloorJson(results, cfg));
}

void RunEvalAte(const AteOptions& o) {
  o.config.Validate();
  const io::Trajectory gt = eval::ReadGroundTruthTrajectory(o.gt);
  const io::Trajectory est = eval::ReadEstimatedTrajectory(o.est);
  const eval::TrajectoryMetrics m = eval::EvaluateTrajectory(gt, est, o.config);
  std::fputs(eval::FormatTrajectoryTable(m).c_str(), stdout);
  if (!o.json.empty()) io::WriteFileAtomically(o.json, eval::TrajectoryMetricsJson(m));
  if (!o.plot.empty()) eval::WriteTrajectoryPlot(gt, est, m, o.plot);
}
#endif

/// Adds `strux eval floor`.
void RegisterEvalFloor(CLI::App* sub) {
  auto o = std::make_shared<FloorOptions>();
  CLI::App* floor = sub->add_subcommand(
      "floor",
      "Per frame: is the reference floor among the run's planes / floor components "
      "(2 deg, 3 cm)?");
  floor->add_option("--dataset", o->dataset, "Dataset spec KIND:DIR (repeat with --pred)")
      ->required();
  floor->add_option("--pred", o->pred, "strux detect output folder (planes.jsonl)")->required();
  floor->add_option("--json", o->json, "Also write the results (per frame too) as JSON");
  floor
      ->add_option("--reference", o->reference,
                   "Reference floor: auto (ground truth when DIR/scene.json exists, else fit), "
                   "gt, fit")
      ->check(CLI::IsMember({"auto", "gt", "fit"}))
      ->capture_default_str();
  floor->add_option("--angle-tol-deg", o->angle_tol_deg, "Max normal angle, degrees")
      ->capture_default_str();
  floor->add_option("--offset-tol-m", o->offset_tol_m, "Max offset difference, metres")
      ->capture_default_str();
  floor
      ->add_option("--min-visible-fraction", o->min_visible_fraction,
                   "A frame sees the floor when this fraction of its pixels lie within 3 cm of "
                   "it (3000 px at 640x480)")
      ->capture_default_str();
  floor->add_option("--block", o->block, "Table rows per block of N frame indices (0: none)")
      ->capture_default_str();
  floor
      ->add_option("--max-fit-frames", o->max_fit_frames,
                   "Fit the reference floor to at most N posed frames (evenly spaced)")
      ->capture_default_str();
  floor
      ->add_option("--fit-block", o->fit_block,
                   "Fit one reference floor per block of N frame indices (0: one for the "
                   "whole sequence)")
      ->capture_default_str();
  floor
      ->add_option("--frame-refit-band-m", o->frame_refit_band_m,
                   "Refit the reference floor to each frame's own depth within this band of it, "
                   "metres (0: off); removes pose error from the score")
      ->capture_default_str();
  floor->callback([o]() {
#ifdef STRUX_HAS_EVAL
    RunEvalFloor(*o);
#else
    throw std::runtime_error("strux was built without strux::eval (needs strux::synth_io)");
#endif
  });
}

void RegisterEvalMap(CLI::App* sub) {
  auto o = std::make_shared<MapEvalOptions>();
  CLI::App* map = sub->add_subcommand(
      "map",
      "Map-level precision/recall/F1 of strux map's components, rooms and corridors "
      "against strux synth ground truth");
  map->add_option("--gt", o->gt, "strux synth sequence folder (or a folder of them)")->required();
  map->add_option("--pred", o->pred, "strux map output folder (or a folder of them)")->required();
  map->add_option("--json", o->json, "Also write the table as JSON");
  map->add_option("--angle-tol-deg", o->config.angle_tol_deg,
                  "Max normal angle of a match, degrees")
      ->capture_default_str();
  map->add_option("--offset-tol-m", o->config.offset_tol_m,
                  "Max distance of a component's centroid to the true plane, metres")
      ->capture_default_str();
  map->add_option("--min-pixels", o->config.min_pixels,
                  "A plane is clearly visible in a frame with this many pixels")
      ->capture_default_str();
  map->add_option("--min-frames", o->config.min_frames,
                  "A plane must be found when clearly visible in this many frames")
      ->capture_default_str();
  map->add_option("--min-room-iou", o->config.min_room_iou,
                  "Min floor-polygon IoU of a matched room")
      ->capture_default_str();
  map->callback([o]() {
#ifdef STRUX_HAS_EVAL
    RunEvalMap(*o);
#else
    throw std::runtime_error("strux was built without strux::eval (needs strux::synth_io)");
#endif
  });
}

/// Adds `strux eval ate`.
void RegisterEvalAte(CLI::App* sub) {
#ifdef STRUX_HAS_EVAL
  auto o = std::make_shared<AteOptions>();
  CLI::App* ate = sub->add_subcommand(
      "ate",
      "Trajectory error of a SLAM run (TUM evaluate_ate.py / evaluate_rpe.py): ATE after "
      "Horn alignment, RPE per second, share of the ground truth tracked");
  ate->add_option("--gt", o->gt,
                  "Ground truth: TUM trajectory file, TUM folder (groundtruth.txt) or 7-Scenes "
                  "folder (frame-N.pose.txt, N / 30 s)")
      ->required();
  ate->add_option(
         "--est", o->est,
         "Estimated trajectory, TUM format (or a strux slam --out folder: its trajectory.txt)")
      ->required();
  ate->add_option("--max-time-diff-s", o->config.max_time_diff_s,
                  "Max timestamp difference of an associated pair, seconds")
      ->capture_default_str();
  ate->add_flag("--scale", o->config.with_scale,
                "Also align the scale (sim(3), Umeyama); default SE(3)");
  ate->add_option("--rpe-delta-s", o->config.rpe_delta_s, "RPE step, seconds")
      ->capture_default_str();
  ate->add_option("--json", o->json, "Also write the numbers as JSON");
  ate->add_option("--plot", o->plot, "Top view of both trajectories: FILE.png or FILE.svg")
      ->check(CLI::Validator(
          [](std::string& path) -> std::string {
            std::string lower = path;
            for (char& ch : lower)
              ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
            const auto ends = [&lower](const std::string& ext) {
              return lower.size() >= ext.size() &&
                     lower.compare(lower.size() - ext.size(), ext.size(), ext) == 0;
            };
            return ends(".png") || ends(".svg") ? "" : "the plot file must end in .png or .svg";
          },
          "FILE.png|FILE.svg"));
  ate->callback([o]() { RunEvalAte(*o); });
#else
  CLI::App* ate = sub->add_subcommand("ate", "Trajectory error of a SLAM run (needs strux::eval)");
  ate->allow_extras();
  ate->callback([]() {
    throw std::runtime_error("strux was built without strux::eval (needs strux::synth_io)");
  });
#endif
}

}  // namespace

void RegisterEval(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("eval", "Metrics against ground truth");
  sub->require_subcommand(1);
  auto o = std::make_shared<EvalOptions>();
  CLI::App* frames = sub->add_subcommand(
      "frames", "Frame-level precision/recall/F1 of components against strux synth ground truth");
  frames->add_option("--gt", o->gt, "strux synth sequence folder (or a folder of them)")
      ->required();
  frames
      ->add_option("--pred", o->pred,
                   "strux detect --segmenter output folder (or a folder of them)")
      ->required();
  frames->add_option("--csv", o->csv, "Also write the table as CSV");
  frames->add_option("--json", o->json, "Also write the table as JSON");
  frames->add_option("--plot", o->plot_dir,
                     "Also draw PNG charts into DIR: per_class.png (precision, recall, F1 per "
                     "class) and timeline.png (found / missed / false positives per frame)");
  frames->add_option("--angle-tol-deg", o->angle_tol_deg, "Max normal angle of a TP, degrees");
  frames->add_option("--offset-tol-m", o->offset_tol_m, "Max offset difference of a TP, metres");
  frames->add_option("--min-coverage", o->min_coverage,
                     "Min fraction of a component's visible pixels a TP covers");
  frames->add_option("--min-pixels", o->min_pixels,
                     "Components with fewer visible pixels are not evaluated");
  frames->add_option("--min-fraction", o->min_fraction,
                     "Components below this fraction of the image are not evaluated");
  frames->callback([o]() {
#ifdef STRUX_HAS_EVAL
    RunEvalFrames(*o);
#else
    throw std::runtime_error("strux was built without strux::eval (needs strux::synth_io)");
#endif
  });
  RegisterEvalFloor(sub);
  RegisterEvalMap(sub);
  RegisterEvalAte(sub);
}

}  // namespace strux::apps
