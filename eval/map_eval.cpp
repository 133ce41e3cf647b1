#include "eval/map_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>

#include "io/dataset.hpp"
#include "io/errors.hpp"
#include "io/scene_graph_io.hpp"
#include "io/trajectory.hpp"
#include "synth/ground_truth.hpp"
#include "synth/ground_truth_io.hpp"

namespace strux::eval {
namespace {

namespace fs = std::filesystem;

/// Distance of the component's centroid to the unit's plane, or +inf when they do not match by
/// label and normal.
double MatchDistance(const GtPlaneUnit& g, const MapComponentView& p, const MapEvalConfig& c) {
  if (g.label != p.label || g.plane_world.AngleDeg(p.plane_world) > c.angle_tol_deg)
    return INFINITY;
  const double dist = std::abs(g.plane_world.SignedDistance(p.centroid_world));
  return dist <= c.offset_tol_m ? dist : INFINITY;
}

/// The ground-truth planes of a scene, with the frames they were clearly visible in.
std::vector<GtPlaneUnit> PlaneUnits(const synth::GroundTruthScene& scene, const std::string& gt_dir,
                                    const MapEvalConfig& config) {
  std::map<int, GtPlaneUnit> units;  // by plane id
  std::set<int> curved_planes;
  std::vector<int> unit_of_comp(scene.components.size(), -1);
  for (const auto& c : scene.components) {
    if ((c.type != "wall" && c.type != "floor") || c.plane_id < 0) continue;
    // A facet of a curved wall is no planar component: a unit that is never required, so a
    // map component on it is ignored rather than a false positive (as in eval frames).
    if (c.curved) curved_planes.insert(c.plane_id);
    GtPlaneUnit& u = units[c.plane_id];
    u.plane_id = c.plane_id;
    u.label = c.type;
    u.plane_world = scene.planes.at(static_cast<size_t>(c.plane_id));
    unit_of_comp[static_cast<size_t>(c.id)] = c.plane_id;
  }
  io::DatasetOptions dopt;
  dopt.load_color = false;
  dopt.check_depth = false;  // frames without depth (a glass wall) still count
  const auto dataset = io::OpenDataset("tum:" + gt_dir, dopt);
  const size_t n = dataset->size();
  const size_t step = std::max<size_t>(1, (n + config.max_frames - 1) / config.max_frames);
  for (size_t i = 0; i < n; i += step) {
    const RgbdFrame f = dataset->Read(i);
    const Image<uint16_t> instance =
        synth::ReadInstanceImage(synth::GroundTruthImagePath(gt_dir, "instance", f.color_name));
    std::map<int, int> pixels;  // plane id -> pixels in this frame
    for (const auto& [comp, px] : synth::ComponentPixelCounts(scene, instance)) {
      if (comp >= 0 && static_cast<size_t>(comp) < unit_of_comp.size() &&
          unit_of_comp[static_cast<size_t>(comp)] >= 0)
        pixels[unit_of_comp[static_cast<size_t>(comp)]] += px;
    }
    for (const auto& [plane, px] : pixels) units[plane].visible_frames += px >= config.min_pixels;
  }
  // Frames were subsampled: scale the count back to the sequence.
  std::vector<GtPlaneUnit> out;
  for (auto& [id, u] : units) {
    u.visible_frames *= static_cast<int>(step);
    u.required = u.visible_frames >= config.min_frames && curved_planes.count(id) == 0;
    out.push_back(u);
  }
  return out;
}

/// Ground-truth spaces, visited when a ground-truth camera position lies in the floor outline.
std::vector<GtSpace> Spaces(const synth::GroundTruthScene& scene,
                            const std::vector<Eigen::Vector2d>& camera_xy) {
  std::vector<GtSpace> out;
  for (const auto& r : scene.rooms) {
    GtSpace s;
    s.id = r.id;
    s.type = r.type;
    s.polygon_xy = r.floor_polygon;
    for (const auto& c : camera_xy) s.visited = s.visited || PointInPolygon(s.polygon_xy, c);
    out.push_back(std::move(s));
  }
  return out;
}

std::string Row(const std::string& name, int units, int comps, const MatchCounts& c,
                const MatchCounts& r, const MatchCounts& k) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "%-22s %7d %5d | %6.3f %6.3f %6.3f | %3d %6.3f %6.3f | %3d %6.3f %6.3f\n",
                name.c_str(), units, comps, c.Precision(), c.Recall(), c.F1(), r.tp + r.fn,
                r.Precision(), r.Recall(), k.tp + k.fn, k.Precision(), k.Recall());
  return buf;
}

nlohmann::json CountsJson(const MatchCounts& c) {
  return {{"tp", c.tp},
          {"fp", c.fp},
          {"fn", c.fn},
          {"ignored", c.ignored},
          {"precision", c.Precision()},
          {"recall", c.Recall()},
          {"f1", c.F1()}};
}

}  // namespace

MatchCounts MatchComponents(const std::vector<GtPlaneUnit>& gt,
                            const std::vector<MapComponentView>& pred,
                            const MapEvalConfig& config) {
  // All (distance, unit, prediction) candidate pairs, closest first: greedy one-to-one.
  struct Pair {
    double dist;
    size_t g, p;
  };
  std::vector<Pair> pairs;
  for (size_t g = 0; g < gt.size(); ++g)
    for (size_t p = 0; p < pred.size(); ++p) {
      const double d = MatchDistance(gt[g], pred[p], config);
      if (std::isfinite(d)) pairs.push_back({d, g, p});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.dist < b.dist || (a.dist == b.dist && (a.g < b.g || (a.g == b.g && a.p < b.p)));
  });
  std::vector<char> unit_used(gt.size(), 0), pred_used(pred.size(), 0);
  MatchCounts c;
  for (const Pair& pr : pairs) {
    if (unit_used[pr.g] || pred_used[pr.p]) continue;
    unit_used[pr.g] = pred_used[pr.p] = 1;
    if (gt[pr.g].required)
      ++c.tp;
    else
      ++c.ignored;  // found a don't-care plane: neither credited nor penalised
  }
  for (size_t g = 0; g < gt.size(); ++g) c.fn += gt[g].required && !unit_used[g];
  // Unmatched predictions: false positives, also when they lie on an already matched required
  // plane; those that match only don't-care planes are ignored.
  for (size_t p = 0; p < pred.size(); ++p) {
    if (pred_used[p]) continue;
    bool any = false, required = false;
    for (size_t g = 0; g < gt.size(); ++g) {
      if (!std::isfinite(MatchDistance(gt[g], pred[p], config))) continue;
      any = true;
      required = required || gt[g].required;
    }
    if (any && !required)
      ++c.ignored;
    else
      ++c.fp;
  }
  return c;
}

double PolygonIoU(const Polygon2d& a, const Polygon2d& b, double cell_m) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  Eigen::Vector2d lo = a[0], hi = a[0];
  for (const auto* poly : {&a, &b})
    for (const auto& p : *poly) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m));
  if (nx <= 0 || ny <= 0 || static_cast<double>(nx) * ny > 4e7) return 0.0;
  long inter = 0, uni = 0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const Eigen::Vector2d p = lo + cell_m * Eigen::Vector2d(x + 0.5, y + 0.5);
      const bool ia = PointInPolygon(a, p), ib = PointInPolygon(b, p);
      inter += ia && ib;
      uni += ia || ib;
    }
  return uni > 0 ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

MatchCounts MatchSpaces(const std::vector<GtSpace>& gt, const std::vector<MapSpaceView>& pred,
                        const std::string& type, const MapEvalConfig& config) {
  struct Pair {
    double iou;
    size_t g, p;
  };
  std::vector<Pair> pairs;
  for (size_t g = 0; g < gt.size(); ++g) {
    if (gt[g].type != type || !gt[g].visited) continue;
    for (size_t p = 0; p < pred.size(); ++p) {
      if (pred[p].type != type) continue;
      const double iou = PolygonIoU(gt[g].polygon_xy, pred[p].polygon_xy);
      if (iou >= config.min_room_iou) pairs.push_back({iou, g, p});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  std::vector<char> g_used(gt.size(), 0), p_used(pred.size(), 0);
  MatchCounts c;
  for (const Pair& pr : pairs) {
    if (g_used[pr.g] || p_used[pr.p]) continue;
    g_used[pr.g] = p_used[pr.p] = 1;
    ++c.tp;
  }
  for (size_t g = 0; g < gt.size(); ++g) c.fn += gt[g].type == type && gt[g].visited && !g_used[g];
  for (size_t p = 0; p < pred.size(); ++p) c.fp += pred[p].type == type && !p_used[p];
  return c;
}

MapSequenceResult EvaluateMapSequence(const std::string& gt_dir, const std::string& pred_dir,
                                      const MapEvalConfig& config) {
  config.Validate();
  const synth::GroundTruthScene scene =
      synth::LoadGroundTruthScene((fs::path(gt_dir) / "scene.json").string());
  const io::SceneGraphFile graph =
      io::ReadSceneGraphJson((fs::path(pred_dir) / "scene_graph.json").string());
  MapSequenceResult res;
  res.sequence = scene.preset.empty() ? fs::path(gt_dir).filename().string() : scene.preset;
  const std::vector<GtPlaneUnit> units = PlaneUnits(scene, gt_dir, config);
  for (const auto& u : units) res.required_units += u.required;
  std::vector<MapComponentView> comps;
  for (const auto& c : graph.components)
    comps.push_back({c.id, ToString(c.label), c.plane_world, c.centroid_world});
  res.map_components = static_cast<int>(comps.size());
  res.components = MatchComponents(units, comps, config);
  // Spaces: the ground-truth trajectory says which were walked in (read directly: no images).
  std::vector<Eigen::Vector2d> camera_xy;
  for (const io::StampedPose& p :
       io::ReadTumTrajectory((fs::path(gt_dir) / "groundtruth.txt").string()).samples) {
    if (p.finite) camera_xy.push_back(p.t_world_camera.head<2>());
  }
  const std::vector<GtSpace> spaces = Spaces(scene, camera_xy);
  std::vector<MapSpaceView> pred_spaces;
  for (const auto& r : graph.rooms) {
    MapSpaceView v{r.id, ToString(r.type), {}};
    for (const auto& p : r.polygon_world) v.polygon_xy.push_back(p.head<2>());
    pred_spaces.push_back(std::move(v));
  }
  res.rooms = MatchSpaces(spaces, pred_spaces, "room", config);
  res.corridors = MatchSpaces(spaces, pred_spaces, "corridor", config);
  return res;
}

std::string FormatMapTable(const std::vector<MapSequenceResult>& results) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-22s %7s %5s | %6s %6s %6s | %3s %6s %6s | %3s %6s %6s\n",
                "Sequence", "#Planes", "#Map", "P", "R", "F1", "#R", "R.P", "R.R", "#C", "C.P",
                "C.R");
  out += buf;
  out += std::string(92, '-') + "\n";
  MatchCounts c, r, k;
  int units = 0, comps = 0;
  for (const auto& s : results) {
    out += Row(s.sequence, s.required_units, s.map_components, s.components, s.rooms, s.corridors);
    c += s.components, r += s.rooms, k += s.corridors;
    units += s.required_units, comps += s.map_components;
  }
  out += std::string(92, '-') + "\n";
  out += Row("Total", units, comps, c, r, k);
  std::snprintf(buf, sizeof(buf),
                "(components: TP %d, FP %d, FN %d, ignored %d; rooms TP %d FP %d FN %d; corridors "
                "TP %d FP %d FN %d)\n",
                c.tp, c.fp, c.fn, c.ignored, r.tp, r.fp, r.fn, k.tp, k.fp, k.fn);
  out += buf;
  return out;
}

std::string FormatMapJson(const std::vector<MapSequenceResult>& results) {
  nlohmann::json seqs = nlohmann::json::array();
  MatchCounts c, r, k;
  for (const auto& s : results) {
    seqs.push_back({{"sequence", s.sequence},
                    {"required_planes", s.required_units},
                    {"map_components", s.map_components},
                    {"components", CountsJson(s.components)},
                    {"rooms", CountsJson(s.rooms)},
                    {"corridors", CountsJson(s.corridors)}});
    c += s.components, r += s.rooms, k += s.corridors;
  }
  nlohmann::json j{
      {"sequences", seqs},
      {"total",
       {{"components", CountsJson(c)}, {"rooms", CountsJson(r)}, {"corridors", CountsJson(k)}}}};
  return j.dump(2) + "\n";
}

}  // namespace strux::eval
