#include "eval/synth_eval.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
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

Counts Total(const std::vector<SequenceResult>& results) {
  Counts t;
  for (const auto& r : results) t += r.counts;
  return t;
}

}  // namespace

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
  std::ifstream in(jsonl);
  if (!in) throw io::InputError(jsonl, "missing (run strux detect --segmenter ... first)");
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string where = jsonl + ":" + std::to_string(line_no);
    nlohmann::json rec;
    try {
      rec = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw io::InputError(where, std::string("malformed JSON: ") + e.what());
    }
    if (!rec.contains("frame") || !rec.contains("components"))
      throw io::InputError(where, "expected 'frame' and 'components'");
    const size_t frame = rec["frame"].get<size_t>();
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
    std::vector<DetectionView> det;
    for (const auto& c : rec["components"]) {
      DetectionView d;
      d.label = c.at("label").get<std::string>();
      d.plane_cam = Plane{Vec3(c.at("normal"), where).normalized(), c.at("d").get<double>()};
      d.mask_id = c.at("id").get<int>() + 1;
      det.push_back(d);
    }
    Image<uint16_t> mask(instance.width, instance.height, 1, 0);
    if (!det.empty()) mask = io::ReadComponentMask(io::ComponentMaskPath(pred_dir, frame));
    res.counts += EvaluateFrame(gt, comp_img, det, mask, config);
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
