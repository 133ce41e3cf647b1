#include "eval/synth_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>

#include "io/components_writer.hpp"
#include "io/dataset.hpp"
#include "io/errors.hpp"
#include "synth/ground_truth.hpp"
#include "synth/ground_truth_io.hpp"

namespace strux::eval {
namespace {

namespace fs = std::filesystem;

Eigen::Vector3d Vec3(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw io::InputError(where, "expected a 3-vector");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

/// The detection mask at `path`, which must have the size of the frame's `instance` image.
Image<uint16_t> ReadMaskSized(const std::string& path, const Image<uint16_t>& instance) {
  Image<uint16_t> mask = io::ReadComponentMask(path);
  if (mask.width != instance.width || mask.height != instance.height) {
    throw io::InputError(path, "detection mask is " + std::to_string(mask.width) + "x" +
                                   std::to_string(mask.height) + ", expected " +
                                   std::to_string(instance.width) + "x" +
                                   std::to_string(instance.height) + " like the frame");
  }
  return mask;
}

/// One detection of a components.jsonl record.
DetectionView DetectionOf(const nlohmann::json& c, const std::string& where) {
  if (!c.is_object()) throw io::InputError(where, "expected each component to be an object");
  DetectionView d;
  d.label = c.at("label").get<std::string>();
  const Eigen::Vector3d n = Vec3(c.at("normal"), where);
  const double offset = c.at("d").get<double>();
  if (!n.allFinite() || n.norm() < 1e-9 || !std::isfinite(offset))
    throw io::InputError(where, "component with a zero or non-finite normal or offset");
  d.plane_cam = Plane{n.normalized(), offset};
  const int id = c.at("id").get<int>();
  if (id < 0 || id >= 65535)
    throw io::InputError(where, "component id must be in 0..65534, got " + std::to_string(id));
  d.mask_id = id + 1;
  return d;
}

Counts Total(const std::vector<SequenceResult>& results) {
  Counts t;
  for (const auto& r : results) t += r.counts;
  return t;
}

/// EvaluateFrame on the components and detections of class `label` only.
Counts ClassCounts(const std::string& label, const std::vector<GtView>& gt,
                   const Image<int>& gt_components, const std::vector<DetectionView>& det,
                   const Image<uint16_t>& mask, const FrameEvalConfig& config) {
  std::vector<GtView> g;
  std::copy_if(gt.begin(), gt.end(), std::back_inserter(g),
               [&](const GtView& v) { return v.label == label; });
  std::vector<DetectionView> d;
  std::copy_if(det.begin(), det.end(), std::back_inserter(d),
               [&](const DetectionView& v) { return v.label == label; });
  return EvaluateFrame(g, gt_components, d, mask, config);
}

}  // namespace

ComponentsRecord ParseComponentsLine(const std::string& line, const std::string& where) {
  ComponentsRecord out;
  try {
    const nlohmann::json rec = nlohmann::json::parse(line);
    if (!rec.is_object() || !rec.contains("frame") || !rec.contains("components") ||
        !rec["components"].is_array())
      throw io::InputError(where, "expected an object with 'frame' and a 'components' array");
    if (!rec["frame"].is_number_unsigned())
      throw io::InputError(where,
                           "'frame' must be a non-negative integer, got " + rec["frame"].dump());
    out.frame = rec["frame"].get<size_t>();
    for (const auto& c : rec["components"]) out.detections.push_back(DetectionOf(c, where));
  } catch (const nlohmann::json::exception& e) {
    // nlohmann's messages name no file; `where` is FILE:LINE.
    throw io::InputError(where, std::string("malformed record: ") + e.what());
  }
  return out;
}

SequenceResult EvaluateSynthSequence(const std::string& gt_dir, const std::string& pred_dir,
                                     const FrameEvalConfig& config) {
  config.Validate();
  const std::string scene_path = (fs::path(gt_dir) / "scene.json").string();
  const synth::GroundTruthScene scene = synth::LoadGroundTruthScene(scene_path);
  SequenceResult res;
  res.sequence = scene.preset.empty() ? fs::path(gt_dir).filename().string() : scene.preset;
  for (const auto& c : scene.components) res.gt_components += c.type == "wall" || c.type == "floor";
  // Instance id -> component id.
  std::vector<int> to_comp;
  for (const auto& s : scene.surfaces) {
    if (s.id < 0) continue;
    if (static_cast<size_t>(s.id) >= to_comp.size())
      to_comp.resize(static_cast<size_t>(s.id) + 1, -1);
    to_comp[static_cast<size_t>(s.id)] = s.component_id;
  }
  io::DatasetOptions dopt;
  dopt.load_color = false;
  const auto dataset = io::OpenDataset("tum:" + gt_dir, dopt);

  const std::string jsonl = (fs::path(pred_dir) / "components.jsonl").string();
  if (auto problem = io::NotARegularFile(jsonl)) {
    throw io::InputError(jsonl, *problem == "file not found"
                                    ? "missing (run strux detect --segmenter ... first)"
                                    : *problem);
  }
  std::ifstream in(jsonl);
  if (!in) throw io::InputError(jsonl, "cannot open file");
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string where = jsonl + ":" + std::to_string(line_no);
    const ComponentsRecord rec = ParseComponentsLine(line, where);
    const size_t frame = rec.frame;
    if (frame >= dataset->size())
      throw io::InputError(where, "frame " + std::to_string(frame) + " is not in " + gt_dir);
    const RgbdFrame f = dataset->Read(frame);
    if (!f.T_world_camera)
      throw io::InputError(gt_dir, "no ground-truth pose for frame " + std::to_string(frame));
    const Image<uint16_t> instance =
        synth::ReadInstanceImage(synth::GroundTruthImagePath(gt_dir, "instance", f.color_name));
    // Ground truth of the frame: visible wall/floor components and the component image.
    std::vector<GtView> gt;
    for (const auto& vc :
         synth::VisibleComponents(scene, instance, *f.T_world_camera, 1, {"wall", "floor"})) {
      gt.push_back({vc.component_id, vc.type, vc.plane_cam, vc.pixels, vc.curved});
    }
    Image<int> comp_img(instance.width, instance.height, 1, -1);
    for (size_t i = 0; i < instance.data.size(); ++i) {
      const uint16_t id = instance.data[i];
      if (id > 0 && id < to_comp.size()) comp_img.data[i] = to_comp[id];
    }
    // Detections of the frame.
    const std::vector<DetectionView>& det = rec.detections;
    Image<uint16_t> mask(instance.width, instance.height, 1, 0);
    if (!det.empty()) mask = ReadMaskSized(io::ComponentMaskPath(pred_dir, frame), instance);
    const Counts frame_counts = EvaluateFrame(gt, comp_img, det, mask, config);
    res.counts += frame_counts;
    res.per_frame.push_back({frame, frame_counts});
    for (const char* label : {"wall", "floor"})
      res.per_class[label] += ClassCounts(label, gt, comp_img, det, mask, config);
    ++res.frames;
  }
  if (res.frames == 0) throw io::InputError(jsonl, "no frames to evaluate");
  return res;
}

std::string FormatTable(const std::vector<SequenceResult>& results) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-8s %-22s %13s %7s | %9s %7s %8s\n", "Dataset", "Sequence",
                "#Components", "Frames", "Precision", "Recall", "F1-Score");
  out += buf;
  out += std::string(82, '-') + "\n";
  int comps = 0;
  size_t frames = 0;
  for (const auto& r : results) {
    std::snprintf(buf, sizeof(buf), "%-8s %-22s %13d %7zu | %9.3f %7.3f %8.3f\n", r.dataset.c_str(),
                  r.sequence.c_str(), r.gt_components, r.frames, r.counts.Precision(),
                  r.counts.Recall(), r.counts.F1());
    out += buf;
    comps += r.gt_components;
    frames += r.frames;
  }
  out += std::string(82, '-') + "\n";
  const Counts t = Total(results);
  std::snprintf(buf, sizeof(buf), "%-8s %-22s %13d %7zu | %9.3f %7.3f %8.3f\n", "Total", "", comps,
                frames, t.Precision(), t.Recall(), t.F1());
  out += buf;
  std::snprintf(buf, sizeof(buf),
                "(frame level: TP %ld, FN %ld, credited detections %ld, FP %ld, ignored %ld)\n",
                t.tp, t.fn, t.tp_det, t.fp, t.ignored);
  out += buf;
  return out;
}

std::string FormatCsv(const std::vector<SequenceResult>& results) {
  std::string out = "dataset,sequence,components,frames,tp,fp,fn,precision,recall,f1\n";
  char buf[256];
  auto row = [&](const std::string& ds, const std::string& seq, int comps, size_t frames,
                 const Counts& c) {
    std::snprintf(buf, sizeof(buf), "%s,%s,%d,%zu,%ld,%ld,%ld,%.4f,%.4f,%.4f\n", ds.c_str(),
                  seq.c_str(), comps, frames, c.tp, c.fp, c.fn, c.Precision(), c.Recall(), c.F1());
    out += buf;
  };
  int comps = 0;
  size_t frames = 0;
  for (const auto& r : results) {
    row(r.dataset, r.sequence, r.gt_components, r.frames, r.counts);
    comps += r.gt_components;
    frames += r.frames;
  }
  row("total", "", comps, frames, Total(results));
  return out;
}

std::string FormatJson(const std::vector<SequenceResult>& results) {
  auto counts = [](const Counts& c) {
    nlohmann::ordered_json j;
    j["tp"] = c.tp;
    j["fp"] = c.fp;
    j["fn"] = c.fn;
    j["credited_detections"] = c.tp_det;
    j["ignored_detections"] = c.ignored;
    j["precision"] = c.Precision();
    j["recall"] = c.Recall();
    j["f1"] = c.F1();
    return j;
  };
  nlohmann::ordered_json root;
  root["sequences"] = nlohmann::ordered_json::array();
  for (const auto& r : results) {
    nlohmann::ordered_json j;
    j["dataset"] = r.dataset;
    j["sequence"] = r.sequence;
    j["components"] = r.gt_components;
    j["frames"] = r.frames;
    j.update(counts(r.counts));
    root["sequences"].push_back(j);
  }
  root["total"] = counts(Total(results));
  return root.dump(2) + "\n";
}

}  // namespace strux::eval
