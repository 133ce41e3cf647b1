#include "synth/ground_truth_io.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "io/errors.hpp"
#include "io/image_io.hpp"

namespace strux::synth {

namespace {

using json = nlohmann::json;

json V3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
Eigen::Vector3d ToV3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

}  // namespace

std::string GroundTruthSceneToJson(const GroundTruthScene& s) {
  json j;
  j["format"] = "strux-synth-scene";
  j["version"] = 1;
  j["preset"] = s.preset;
  j["seed"] = s.seed;
  j["gravity_world"] = V3(s.gravity_world);
  j["planes"] = json::array();
  for (size_t i = 0; i < s.planes.size(); ++i) {
    j["planes"].push_back({{"id", i}, {"normal", V3(s.planes[i].normal)}, {"d", s.planes[i].d}});
  }
  j["surfaces"] = json::array();
  for (const auto& f : s.surfaces) {
    json poly = json::array();
    for (const auto& p : f.polygon_world) poly.push_back(V3(p));
    j["surfaces"].push_back({{"id", f.id},
                             {"class", ToString(f.cls)},
                             {"nyu40", static_cast<int>(f.cls)},
                             {"normal", V3(f.plane_world.normal)},
                             {"d", f.plane_world.d},
                             {"polygon", poly},
                             {"plane_id", f.plane_id},
                             {"component_id", f.component_id}});
  }
  j["components"] = json::array();
  for (const auto& c : s.components) {
    json jc = {
        {"id", c.id}, {"type", c.type}, {"plane_id", c.plane_id}, {"surface_ids", c.surface_ids}};
    if (c.curved) jc["curved"] = true;  // only arc facets carry the key
    j["components"].push_back(std::move(jc));
  }
  j["rooms"] = json::array();
  for (const auto& r : s.rooms) {
    json poly = json::array();
    for (const auto& p : r.floor_polygon) poly.push_back(json::array({p.x(), p.y()}));
    j["rooms"].push_back({{"id", r.id},
                          {"name", r.name},
                          {"type", r.type},
                          {"wall_ids", r.wall_ids},
                          {"floor_id", r.floor_id},
                          {"ceiling_id", r.ceiling_id},
                          {"floor_polygon", poly}});
  }
  return j.dump(1) + "\n";
}

GroundTruthScene GroundTruthSceneFromJson(const std::string& text, const std::string& source) {
  GroundTruthScene s;
  try {
    const json j = json::parse(text);
    if (j.value("format", "") != "strux-synth-scene") {
      throw io::InputError(source,
                           "not a strux synth scene (\"format\" is not \"strux-synth-scene\")");
    }
    s.preset = j.value("preset", "");
    s.seed = j.value("seed", uint64_t{0});
    if (j.contains("gravity_world")) s.gravity_world = ToV3(j["gravity_world"]);
    for (const auto& p : j.at("planes")) {
      if (p.at("id").get<size_t>() != s.planes.size()) {
        throw io::InputError(source, "plane ids must be 0, 1, 2, ... in order");
      }
      s.planes.push_back({ToV3(p.at("normal")), p.at("d").get<double>()});
    }
    for (const auto& f : j.at("surfaces")) {
      GtSurface g;
      g.id = f.at("id").get<int>();
      g.cls = FromString<SemanticClass>(f.at("class").get<std::string>());
      g.plane_world = {ToV3(f.at("normal")), f.at("d").get<double>()};
      for (const auto& p : f.at("polygon")) g.polygon_world.push_back(ToV3(p));
      g.plane_id = f.value("plane_id", -1);
      g.component_id = f.value("component_id", -1);
      s.surfaces.push_back(g);
    }
    for (const auto& c : j.at("components")) {
      GtComponent g;
      g.id = c.at("id").get<int>();
      g.type = c.at("type").get<std::string>();
      g.plane_id = c.at("plane_id").get<int>();
      g.surface_ids = c.at("surface_ids").get<std::vector<int>>();
      g.curved = c.value("curved", false);
      s.components.push_back(g);
    }
    for (const auto& r : j.at("rooms")) {
      GtRoom g;
      g.id = r.at("id").get<int>();
      g.name = r.value("name", "");
      g.type = r.at("type").get<std::string>();
      g.wall_ids = r.at("wall_ids").get<std::vector<int>>();
      g.floor_id = r.value("floor_id", -1);
      g.ceiling_id = r.value("ceiling_id", -1);
      for (const auto& p : r.at("floor_polygon")) {
        g.floor_polygon.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      }
      s.rooms.push_back(g);
    }
    s.Validate();
  } catch (const io::InputError&) {
    throw;
  } catch (const json::exception& e) {
    throw io::InputError(source, std::string("malformed scene.json: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw io::InputError(source, e.what());
  }
  return s;
}

GroundTruthScene LoadGroundTruthScene(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw io::InputError(path, "cannot open scene.json");
  std::stringstream ss;
  ss << f.rdbuf();
  return GroundTruthSceneFromJson(ss.str(), path);
}

void WriteGroundTruthScene(const GroundTruthScene& scene, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw io::InputError(path, "cannot write scene.json");
  f << GroundTruthSceneToJson(scene);
  if (!f) throw io::InputError(path, "write failed");
}

std::string GroundTruthImagePath(const std::string& dir, const std::string& kind,
                                 const std::string& color_name) {
  const size_t slash = color_name.find_last_of('/');
  const std::string base = slash == std::string::npos ? color_name : color_name.substr(slash + 1);
  return dir + "/" + kind + "/" + base;
}

namespace {
/// The single-channel image at `path`, which must be stored with `bit_depth` bits per sample.
io::GrayImage ReadGray(const std::string& path, int bit_depth) {
  io::GrayImage m = io::ReadGrayImage(path, "ground-truth image");
  if (m.bit_depth != bit_depth) {
    throw io::BadFrameError(path, "expected a single-channel " + std::to_string(bit_depth) +
                                      "-bit image, found " + std::to_string(m.bit_depth) + "-bit");
  }
  return m;
}
}  // namespace

Image<uint16_t> ReadInstanceImage(const std::string& path) {
  return std::move(ReadGray(path, 16).values);
}
Image<uint8_t> ReadLabelImage(const std::string& path) {
  const io::GrayImage m = ReadGray(path, 8);
  Image<uint8_t> img(m.values.width, m.values.height, 1);
  std::copy(m.values.data.begin(), m.values.data.end(), img.data.begin());
  return img;
}

}  // namespace strux::synth
