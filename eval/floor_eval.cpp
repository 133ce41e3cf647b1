#include "eval/floor_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "io/dataset.hpp"
#include "io/errors.hpp"
#include "synth/ground_truth_io.hpp"

namespace strux::eval {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Planes per frame of a JSONL file (planes.jsonl: every plane; components.jsonl: the
/// components labelled `label_filter`), in file order.
using FramePlanes = std::vector<std::pair<size_t, std::vector<Plane>>>;

Plane PlaneOf(const nlohmann::json& p, const std::string& where) {
  const auto& n = p.at("normal");
  if (!n.is_array() || n.size() != 3) throw io::InputError(where, "'normal' is not a 3-vector");
  const Eigen::Vector3d normal(n[0].get<double>(), n[1].get<double>(), n[2].get<double>());
  const double d = p.at("d").get<double>();
  if (!normal.allFinite() || normal.norm() < 1e-9 || !std::isfinite(d))
    throw io::InputError(where, "plane with a zero or non-finite normal or offset");
  return Plane{normal.normalized(), d};
}

FramePlanes ReadJsonlPlanes(const std::string& path, const std::string& key,
                            const std::string& label_filter) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path, "cannot open");
  FramePlanes out;
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    try {
      const nlohmann::json rec = nlohmann::json::parse(line);
      if (!rec.contains("frame") || !rec.contains(key) || !rec[key].is_array())
        throw io::InputError(where, "expected 'frame' and a '" + key + "' array");
      std::vector<Plane> planes;
      for (const auto& p : rec[key]) {
        if (!label_filter.empty() && p.value("label", std::string()) != label_filter) continue;
        planes.push_back(PlaneOf(p, where));
      }
      out.emplace_back(rec["frame"].get<size_t>(), std::move(planes));
    } catch (const nlohmann::json::exception& e) {
      throw io::InputError(where, std::string("malformed record: ") + e.what());
    }
  }
  if (out.empty()) throw io::InputError(path, "no frames");
  return out;
}

/// The folder of a dataset spec ("KIND:DIR" or a bare DIR).
std::string DatasetDir(const std::string& spec) {
  for (const char* kind : {"tum:", "icl:", "scannet:", "7scenes:"}) {
    if (spec.rfind(kind, 0) == 0) return spec.substr(std::string(kind).size());
  }
  return spec;
}

/// The distinct world planes of the scene's floor components.
std::vector<Plane> GroundTruthFloors(const std::string& scene_json) {
  const synth::GroundTruthScene scene = synth::LoadGroundTruthScene(scene_json);
  std::vector<Plane> floors;
  for (const auto& c : scene.components) {
    if (c.type != "floor" || c.plane_id < 0) continue;
    const Plane& p = scene.planes.at(static_cast<size_t>(c.plane_id));
    const bool dup = std::any_of(floors.begin(), floors.end(), [&](const Plane& q) {
      return q.AngleDeg(p) < 1e-6 && std::abs(q.d - p.d) < 1e-9;
    });
    if (!dup) floors.push_back(p);
  }
  if (floors.empty()) throw io::InputError(scene_json, "no floor component");
  return floors;
}

/// Fits the world floor to the posed frames [first, last] of `dataset` (at most max_frames,
/// evenly spaced), from scratch or refitted from `seed`. Throws std::runtime_error when there is
/// no posed frame or no floor.
FittedFloor FitFloor(const io::Dataset& dataset, size_t first, size_t last, int max_frames,
                     const std::optional<Plane>& seed = std::nullopt) {
  FittedFloor fit;
  fit.first_frame = first;
  fit.last_frame = last;
  const size_t n = last - first + 1;
  fit.step = std::max<size_t>(1, (n + max_frames - 1) / static_cast<size_t>(max_frames));
  std::vector<RgbdFrame> frames;
  for (size_t i = first; i <= last; i += fit.step) {
    try {
      RgbdFrame f = dataset.Read(i);
      if (f.T_world_camera) frames.push_back(std::move(f));
    } catch (const io::BadFrameError&) {
      // A bad frame is skipped here as strux detect skips it.
    }
  }
  if (frames.empty())
    throw std::runtime_error(dataset.Describe() + ": no posed frames in " + std::to_string(first) +
                             "-" + std::to_string(last) + " to fit the reference floor to");
  fit.frames = frames.size();
  fit.floor_world = seed ? RefitReferenceFloorWorld(frames, *seed) : FitReferenceFloorWorld(frames);
  return fit;
}

/// The fitted reference floors: one for the whole dataset, or one per block of
/// config.fit_block_frames frame indices, each refitted from the whole dataset's floor
/// (RefitReferenceFloorWorld; a block whose refit fails keeps the whole dataset's fit, marked
/// `fallback`).
std::vector<FittedFloor> FitFloors(const io::Dataset& dataset, const FloorEvalConfig& config) {
  const size_t n = dataset.size();
  const FittedFloor whole = FitFloor(dataset, 0, n - 1, config.max_fit_frames);
  if (config.fit_block_frames <= 0) return {whole};
  const size_t block = static_cast<size_t>(config.fit_block_frames);
  std::vector<FittedFloor> fits;
  for (size_t first = 0; first < n; first += block) {
    const size_t last = std::min(n, first + block) - 1;
    try {
      fits.push_back(FitFloor(dataset, first, last, config.max_fit_frames, whole.floor_world));
    } catch (const std::runtime_error&) {
      FittedFloor f = whole;
      f.first_frame = first;
      f.last_frame = last;
      f.fallback = true;
      fits.push_back(f);
    }
  }
  return fits;
}

std::string DescribeFits(const std::vector<FittedFloor>& fits) {
  if (fits.size() == 1) {
    return "fitted to " + std::to_string(fits[0].frames) + " posed frames (every " +
           std::to_string(fits[0].step) + ". frame)";
  }
  size_t fallbacks = 0;
  for (const auto& f : fits) fallbacks += f.fallback;
  std::string s = "refitted per block of " +
                  std::to_string(fits[0].last_frame - fits[0].first_frame + 1) +
                  " frames from the whole sequence's fit (" + std::to_string(fits.size()) + " fits";
  if (fallbacks > 0)
    s += ", " + std::to_string(fallbacks) + " failed and use the whole sequence's fit";
  return s + ")";
}

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void FloorEvalConfig::Validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("FloorEvalConfig: " + what);
  };
  if (!(angle_tol_deg > 0.0)) fail("angle_tol_deg must be > 0");
  if (!(offset_tol_m > 0.0)) fail("offset_tol_m must be > 0");
  if (!(visible_band_m > 0.0)) fail("visible_band_m must be > 0");
  if (!(min_visible_fraction >= 0.0 && min_visible_fraction <= 1.0))
    fail("min_visible_fraction must be in [0, 1]");
  if (block_frames < 0) fail("block_frames must be >= 0");
  if (max_fit_frames < 1) fail("max_fit_frames must be >= 1");
  if (fit_block_frames < 0) fail("fit_block_frames must be >= 0");
  if (!(frame_refit_band_m >= 0.0 && frame_refit_band_m <= 1.0))
    fail("frame_refit_band_m must be in [0, 1] m");
}

FloorFrameResult EvaluateFloorFrame(const DepthImage& depth, const PinholeCamera& camera,
                                    const std::vector<Plane>& floors_cam,
                                    const std::vector<Plane>& planes_cam,
                                    const std::optional<std::vector<Plane>>& floor_components_cam,
                                    const FloorEvalConfig& config) {
  FloorFrameResult r;
  r.has_pose = true;
  for (size_t i = 0; i < floors_cam.size(); ++i) {
    const size_t px = PixelsNearPlane(depth, camera, floors_cam[i], config.visible_band_m);
    if (i == 0 || px > r.floor_pixels) {
      r.floor_pixels = px;
      r.floor_cam = floors_cam[i].OrientedToward(Eigen::Vector3d::Zero());
    }
  }
  const double total = static_cast<double>(depth.width()) * depth.height();
  r.floor_fraction = total > 0 ? r.floor_pixels / total : 0.0;
  r.visible = !floors_cam.empty() && r.floor_fraction >= config.min_visible_fraction;
  if (r.visible && config.frame_refit_band_m > 0.0) {
    // The frame sees the floor by the sequence reference; it is scored on its own floor pixels.
    const size_t min_samples = static_cast<size_t>(config.min_visible_fraction * total / 4.0);
    if (const auto own =
            RefitFloorToFrame(depth, camera, r.floor_cam, config.frame_refit_band_m, min_samples)) {
      r.floor_cam = *own;
      r.frame_refit = true;
    }
  }
  r.planes = BestPlaneMatch(planes_cam, r.floor_cam, config.angle_tol_deg, config.offset_tol_m);
  r.has_components = floor_components_cam.has_value();
  if (r.has_components) {
    r.components = BestPlaneMatch(*floor_components_cam, r.floor_cam, config.angle_tol_deg,
                                  config.offset_tol_m);
  }
  return r;
}

FloorSummary SummarizeFloor(const std::vector<FloorFrameResult>& frames) {
  FloorSummary s;
  std::vector<double> angle, abs_off, off, c_angle, c_abs_off;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FloorFrameResult& f = frames[i];
    s.first_frame = i == 0 ? f.frame : std::min(s.first_frame, f.frame);
    s.last_frame = i == 0 ? f.frame : std::max(s.last_frame, f.frame);
    ++s.frames;
    if (!f.visible) continue;
    ++s.visible;
    if (f.planes.within) {
      ++s.in_planes;
      angle.push_back(f.planes.angle_deg);
      abs_off.push_back(std::abs(f.planes.offset_m));
      off.push_back(f.planes.offset_m);
    }
    if (f.has_components) {
      ++s.with_components;
      if (f.components.within) {
        ++s.in_components;
        c_angle.push_back(f.components.angle_deg);
        c_abs_off.push_back(std::abs(f.components.offset_m));
      }
    }
  }
  s.median_angle_deg = Median(angle);
  s.median_abs_offset_m = Median(abs_off);
  s.median_offset_m = Median(off);
  s.median_comp_angle_deg = Median(c_angle);
  s.median_comp_abs_offset_m = Median(c_abs_off);
  return s;
}

FloorSequenceResult EvaluateFloorSequence(const std::string& dataset_spec,
                                          const std::string& pred_dir,
                                          const FloorEvalConfig& config) {
  config.Validate();
  FloorSequenceResult res;
  res.dataset = dataset_spec;
  res.pred_dir = pred_dir;
  const FramePlanes planes =
      ReadJsonlPlanes((fs::path(pred_dir) / "planes.jsonl").string(), "planes", "");
  const std::string comp_path = (fs::path(pred_dir) / "components.jsonl").string();
  std::map<size_t, std::vector<Plane>> comps;
  res.has_components = fs::exists(comp_path);
  if (res.has_components) {
    for (auto& [frame, p] : ReadJsonlPlanes(comp_path, "components", "floor"))
      comps[frame] = std::move(p);
  }
  io::DatasetOptions dopt;
  dopt.load_color = false;
  const auto dataset = io::OpenDataset(dataset_spec, dopt);
  const std::string scene_json = (fs::path(DatasetDir(dataset_spec)) / "scene.json").string();
  FloorReference ref = config.reference;
  if (ref == FloorReference::kAuto)
    ref = fs::exists(scene_json) ? FloorReference::kGroundTruth : FloorReference::kFit;
  std::vector<Plane> gt_floors;
  if (ref == FloorReference::kGroundTruth) {
    gt_floors = GroundTruthFloors(scene_json);
    res.reference = "ground truth (" + scene_json + ")";
  } else {
    res.fits = FitFloors(*dataset, config);
    res.reference = DescribeFits(res.fits);
  }
  for (const auto& [frame, frame_planes] : planes) {
    if (frame >= dataset->size())
      throw io::InputError(pred_dir + "/planes.jsonl",
                           "frame " + std::to_string(frame) + " is not in " + dataset_spec);
    const RgbdFrame f = dataset->Read(frame);
    FloorFrameResult r;
    std::vector<Plane> floors_world = gt_floors;
    for (const auto& fit : res.fits) {
      if (frame >= fit.first_frame && frame <= fit.last_frame) floors_world = {fit.floor_world};
    }
    if (f.T_world_camera) {
      std::vector<Plane> floors_cam;
      for (const Plane& p : floors_world)
        floors_cam.push_back(p.Transformed(f.T_world_camera->inverse()));
      std::optional<std::vector<Plane>> fc;
      if (res.has_components) {
        const auto it = comps.find(frame);
        if (it != comps.end()) fc = it->second;
      }
      r = EvaluateFloorFrame(f.depth, f.camera, floors_cam, frame_planes, fc, config);
    }
    r.frame = frame;
    res.frames.push_back(r);
  }
  return res;
}

namespace {

std::string Num(double x, int precision, double scale = 1.0) {
  if (!std::isfinite(x)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", precision, x * scale);
  return buf;
}

std::string Count(size_t k, size_t n) {
  if (n == 0) return std::to_string(k) + "/0";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%zu/%zu (%.1f %%)", k, n, 100.0 * k / n);
  return buf;
}

std::string Row(const std::string& label, const FloorSummary& s, bool comps) {
  return "| " + label + " | " + std::to_string(s.frames) + " | " + std::to_string(s.visible) +
         " | " + Count(s.in_planes, s.visible) + " | " +
         (comps ? Count(s.in_components, s.visible) : std::string("–")) + " | " +
         Num(s.median_angle_deg, 2) + " | " + Num(s.median_abs_offset_m, 2, 100.0) + " | " +
         Num(s.median_offset_m, 2, 100.0) + " | " + Num(s.median_comp_angle_deg, 2) + " | " +
         Num(s.median_comp_abs_offset_m, 2, 100.0) + " |\n";
}

/// The frames of `r` split into blocks of `block` frame indices (one block when block == 0).
std::vector<std::vector<FloorFrameResult>> Blocks(const FloorSequenceResult& r, int block) {
  std::map<size_t, std::vector<FloorFrameResult>> by;
  for (const auto& f : r.frames)
    by[block > 0 ? f.frame / static_cast<size_t>(block) : 0].push_back(f);
  std::vector<std::vector<FloorFrameResult>> out;
  for (auto& [k, v] : by) out.push_back(std::move(v));
  return out;
}

nlohmann::ordered_json SummaryJson(const FloorSummary& s) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nullptr; };
  nlohmann::ordered_json j;
  j["first_frame"] = s.first_frame;
  j["last_frame"] = s.last_frame;
  j["frames"] = s.frames;
  j["visible"] = s.visible;
  j["in_planes"] = s.in_planes;
  j["in_planes_fraction"] = s.visible ? num(static_cast<double>(s.in_planes) / s.visible) : nullptr;
  j["with_components"] = s.with_components;
  j["in_components"] = s.in_components;
  j["in_components_fraction"] =
      s.visible ? num(static_cast<double>(s.in_components) / s.visible) : nullptr;
  j["median_angle_deg"] = num(s.median_angle_deg);
  j["median_abs_offset_m"] = num(s.median_abs_offset_m);
  j["median_offset_m"] = num(s.median_offset_m);
  j["median_component_angle_deg"] = num(s.median_comp_angle_deg);
  j["median_component_abs_offset_m"] = num(s.median_comp_abs_offset_m);
  return j;
}

nlohmann::ordered_json MatchJson(const PlaneMatch& m) {
  nlohmann::ordered_json j;
  j["index"] = m.index;
  j["found"] = m.within;
  if (m.index >= 0) {
    j["angle_deg"] = m.angle_deg;
    j["offset_m"] = m.offset_m;
  }
  return j;
}

}  // namespace

std::string FormatFloorTable(const std::vector<FloorSequenceResult>& results,
                             const FloorEvalConfig& config) {
  char crit[512];
  std::snprintf(crit, sizeof(crit),
                "Found = the best plane is within %.1f deg and %.1f cm of the reference floor "
                "(camera frame); a frame sees the floor when >= %.2f %% of its pixels have depth "
                "within %.1f cm of it. Medians over the found frames; offset > 0 = farther than "
                "the reference.\n",
                config.angle_tol_deg, config.offset_tol_m * 100, config.min_visible_fraction * 100,
                config.visible_band_m * 100);
  std::string out = crit;
  for (const auto& r : results) {
    out += "\n" + r.dataset + " vs " + r.pred_dir + "; reference floor: " + r.reference + "\n\n";
    out +=
        "| frames | predicted | see floor | floor in planes | floor component | angle (deg) | "
        "abs offset (cm) | offset (cm) | comp. angle (deg) | comp. abs offset (cm) |\n";
    out += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    const auto blocks = Blocks(r, config.block_frames);
    if (config.block_frames > 0 && blocks.size() > 1) {
      for (const auto& b : blocks) {
        const FloorSummary s = SummarizeFloor(b);
        out += Row(std::to_string(s.first_frame) + "-" + std::to_string(s.last_frame), s,
                   r.has_components);
      }
    }
    out += Row("**all**", SummarizeFloor(r.frames), r.has_components);
  }
  return out;
}

std::string FormatFloorJson(const std::vector<FloorSequenceResult>& results,
                            const FloorEvalConfig& config) {
  nlohmann::ordered_json root;
  root["criteria"] = {{"angle_tol_deg", config.angle_tol_deg},
                      {"offset_tol_m", config.offset_tol_m},
                      {"visible_band_m", config.visible_band_m},
                      {"min_visible_fraction", config.min_visible_fraction},
                      {"block_frames", config.block_frames}};
  root["sequences"] = nlohmann::ordered_json::array();
  for (const auto& r : results) {
    nlohmann::ordered_json j;
    j["dataset"] = r.dataset;
    j["pred"] = r.pred_dir;
    j["reference"] = r.reference;
    j["fits"] = nlohmann::ordered_json::array();
    for (const auto& fit : r.fits) {
      const Eigen::Vector3d& n = fit.floor_world.normal;
      j["fits"].push_back({{"first_frame", fit.first_frame},
                           {"last_frame", fit.last_frame},
                           {"frames", fit.frames},
                           {"step", fit.step},
                           {"fallback", fit.fallback},
                           {"normal_world", {n.x(), n.y(), n.z()}},
                           {"d_world", fit.floor_world.d}});
    }
    j["has_components"] = r.has_components;
    j["all"] = SummaryJson(SummarizeFloor(r.frames));
    j["blocks"] = nlohmann::ordered_json::array();
    for (const auto& b : Blocks(r, config.block_frames))
      j["blocks"].push_back(SummaryJson(SummarizeFloor(b)));
    j["frames"] = nlohmann::ordered_json::array();
    for (const auto& f : r.frames) {
      nlohmann::ordered_json jf;
      jf["frame"] = f.frame;
      jf["has_pose"] = f.has_pose;
      jf["floor_pixels"] = f.floor_pixels;
      jf["visible"] = f.visible;
      jf["planes"] = MatchJson(f.planes);
      if (f.has_components) jf["components"] = MatchJson(f.components);
      j["frames"].push_back(jf);
    }
    root["sequences"].push_back(j);
  }
  return root.dump(1) + "\n";
}

}  // namespace strux::eval
