#include "io/scene_graph_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

namespace strux::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using scene_graph::EdgeType;
using scene_graph::NodeKind;
using scene_graph::NodeName;
using scene_graph::SceneGraph;
using semantics::SemanticClass;

ordered_json Vec3(const Eigen::Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

ordered_json Polygon(const std::vector<Eigen::Vector3d>& poly) {
  auto j = ordered_json::array();
  for (const auto& p : poly) j.push_back(Vec3(p));
  return j;
}

ordered_json RowMajor(const Eigen::Isometry3d& T) {
  auto j = ordered_json::array();
  const Eigen::Matrix4d m = T.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) j.push_back(m(r, c));
  }
  return j;
}

// ---- Reading: every accessor names the file and the JSON path of the field it checks. ----

/// A JSON value with its path in the document ("rooms[2].walls"), for error messages.
struct Field {
  const nlohmann::json& value;
  std::string where;
  const std::string& file;

  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(file, where + ": " + problem);
  }
  Field operator[](const char* key) const {
    if (!value.is_object()) Fail("expected an object");
    const auto it = value.find(key);
    if (it == value.end()) {
      throw InputError(file, (where.empty() ? "" : where + ".") + key + ": missing field");
    }
    return {*it, (where.empty() ? "" : where + ".") + key, file};
  }
  bool Has(const char* key) const { return value.is_object() && value.contains(key); }
  Field At(size_t i) const { return {value[i], where + "[" + std::to_string(i) + "]", file}; }
  size_t ArraySize() const {
    if (!value.is_array()) Fail("expected an array");
    return value.size();
  }
  double Number() const {
    if (!value.is_number()) Fail("expected a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) Fail("expected a finite number");
    return v;
  }
  long long Integer(long long lo, long long hi) const {
    if (!value.is_number_integer()) Fail("expected an integer");
    const long long v = value.get<long long>();
    if (v < lo || v > hi) Fail("integer out of range");
    return v;
  }
  int Int(int lo = std::numeric_limits<int>::min()) const {
    return static_cast<int>(Integer(lo, std::numeric_limits<int>::max()));
  }
  size_t Size() const {
    return static_cast<size_t>(Integer(0, std::numeric_limits<long long>::max()));
  }
  std::string String() const {
    if (!value.is_string()) Fail("expected a string");
    return value.get<std::string>();
  }
  Eigen::Vector3d Vector3() const {
    if (!value.is_array() || value.size() != 3) Fail("expected an array of 3 numbers");
    return {At(0).Number(), At(1).Number(), At(2).Number()};
  }
  std::vector<Eigen::Vector3d> Points() const {
    std::vector<Eigen::Vector3d> out;
    for (size_t i = 0, n = ArraySize(); i < n; ++i) out.push_back(At(i).Vector3());
    return out;
  }
  std::vector<int> Ints(int lo = std::numeric_limits<int>::min()) const {
    std::vector<int> out;
    for (size_t i = 0, n = ArraySize(); i < n; ++i) out.push_back(At(i).Int(lo));
    return out;
  }
  template <typename E>
  E Enum() const {
    try {
      return FromString<E>(String());
    } catch (const std::invalid_argument& e) {
      Fail(e.what());
    }
  }
};

// ---- GraphML ----

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Text that reads back as the same double.
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

/// Text that reads back as the same float (PLY stores float coordinates).
std::string NumF(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", static_cast<double>(static_cast<float>(v)));
  return buf;
}

/// Builds one <node> element with the data keys that apply to it.
class NodeXml {
 public:
  NodeXml(const std::string& id, const std::string& kind, const std::string& label, int layer,
          const Eigen::Vector3d& pos) {
    out_ << "    <node id=\"" << XmlEscape(id) << "\">\n";
    Data("kind", kind);
    Data("label", label);
    Data("layer", std::to_string(layer));
    Data("x", Num(pos.x()));
    Data("y", Num(pos.y()));
    Data("z", Num(pos.z()));
  }
  NodeXml& Data(const std::string& key, const std::string& value) {
    out_ << "      <data key=\"" << key << "\">" << XmlEscape(value) << "</data>\n";
    return *this;
  }
  std::string Done() {
    out_ << "    </node>\n";
    return out_.str();
  }

 private:
  std::ostringstream out_;
};

Eigen::Vector3d ComponentAnchor(const mapping::MapComponent& c) {
  return scene_graph::ComponentCentroidWorld(c);
}

/// Where a storey is: the mean of its floors' (else its spaces') positions, moved along up to
/// the storey's height.
Eigen::Vector3d StoreyAnchor(const SceneGraph& g, const scene_graph::Storey& s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& c : g.components) {
    if (!std::count(s.floor_ids.begin(), s.floor_ids.end(), c.id)) continue;
    sum += ComponentAnchor(c);
    ++n;
  }
  if (n == 0) {
    for (const auto& r : g.rooms) {
      if (!std::count(s.room_ids.begin(), s.room_ids.end(), r.id)) continue;
      sum += r.center_world;
      ++n;
    }
  }
  const Eigen::Vector3d mean = n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
  return mean + (s.height_m - g.up_world.dot(mean)) * g.up_world;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& text) {
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec || !fs::is_directory(target.parent_path())) {
      throw InputError(path, "cannot create output folder" + (ec ? ": " + ec.message() : ""));
    }
  }
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::out | std::ios::trunc | std::ios::binary);
    if (!out) throw InputError(partial, "cannot open for writing");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(partial, ec);
      throw InputError(partial, "write failed (disk full?)");
    }
  }
  fs::rename(partial, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw InputError(path, "cannot rename " + partial + ": " + ec.message());
  }
}

SceneGraphFile ToSceneGraphFile(const SceneGraph& g) {
  SceneGraphFile f;
  f.up_world = g.up_world;
  for (const auto& c : g.components) {
    SceneGraphComponent sc;
    sc.id = c.id;
    sc.label = c.label;
    sc.plane_world = c.plane_world;
    sc.polygon_world = scene_graph::ComponentOutlineWorld(c);
    sc.centroid_world = scene_graph::ComponentCentroidWorld(c);
    sc.segments_world = scene_graph::SegmentPolygonsWorld(c);
    for (const auto& s : c.segments) sc.segment_observations.push_back(s.observations);
    sc.observations = c.observations;
    sc.missed = c.missed;
    sc.first_frame = c.first_frame;
    sc.last_frame = c.last_frame;
    sc.keyframes = c.keyframes;
    f.components.push_back(std::move(sc));
  }
  f.rooms = g.rooms;
  f.doors = g.doors;
  f.keyframes = g.keyframes;
  f.storeys = g.storeys;
  f.edges = g.edges;
  return f;
}

nlohmann::ordered_json SceneGraphJson(const SceneGraph& g) {
  const SceneGraphFile f = ToSceneGraphFile(g);
  ordered_json j;
  j["format"] = "strux-scene-graph";
  j["version"] = kSceneGraphJsonVersion;
  j["up_world"] = Vec3(f.up_world);
  auto comps = ordered_json::array();
  for (const auto& c : f.components) {
    ordered_json jc;
    jc["id"] = c.id;
    jc["label"] = ToString(c.label);
    jc["normal_world"] = Vec3(c.plane_world.normal);
    jc["d_world"] = c.plane_world.d;
    jc["polygon_world"] = Polygon(c.polygon_world);
    jc["centroid_world"] = Vec3(c.centroid_world);
    auto segs = ordered_json::array();
    for (size_t i = 0; i < c.segments_world.size(); ++i) {
      segs.push_back({{"polygon_world", Polygon(c.segments_world[i])},
                      {"observations", c.segment_observations[i]}});
    }
    jc["segments"] = std::move(segs);
    jc["observations"] = c.observations;
    jc["missed"] = c.missed;
    jc["first_frame"] = c.first_frame;
    jc["last_frame"] = c.last_frame;
    jc["keyframes"] = c.keyframes;
    comps.push_back(std::move(jc));
  }
  j["components"] = std::move(comps);
  auto rooms = ordered_json::array();
  for (const auto& r : f.rooms) {
    rooms.push_back({{"id", r.id},
                     {"type", ToString(r.type)},
                     {"walls", r.wall_ids},
                     {"floor", r.floor_id},
                     {"center_world", Vec3(r.center_world)},
                     {"polygon_world", Polygon(r.polygon_world)}});
  }
  j["rooms"] = std::move(rooms);
  auto doors = ordered_json::array();
  for (const auto& d : f.doors) {
    doors.push_back({{"id", d.id},
                     {"wall", d.wall_id},
                     {"spaces", d.space_ids},
                     {"center_world", Vec3(d.center_world)},
                     {"width_m", d.width_m}});
  }
  j["doors"] = std::move(doors);
  auto kfs = ordered_json::array();
  for (size_t i = 0; i < f.keyframes.size(); ++i) {
    const auto& k = f.keyframes[i];
    kfs.push_back({{"id", i},
                   {"frame", k.frame},
                   {"timestamp", k.timestamp},
                   {"T_world_camera", RowMajor(k.T_world_camera)}});
  }
  j["keyframes"] = std::move(kfs);
  auto storeys = ordered_json::array();
  for (const auto& s : f.storeys) {
    storeys.push_back(
        {{"id", s.id}, {"height_m", s.height_m}, {"floors", s.floor_ids}, {"rooms", s.room_ids}});
  }
  j["storeys"] = std::move(storeys);
  auto edges = ordered_json::array();
  for (const auto& e : f.edges) {
    ordered_json je{{"source", e.source}, {"target", e.target}, {"type", ToString(e.type)}};
    if (e.type == EdgeType::kAdjacentTo) je["door"] = e.door_id;
    edges.push_back(std::move(je));
  }
  j["edges"] = std::move(edges);
  return j;
}

void WriteSceneGraphJson(const SceneGraph& graph, const std::string& path) {
  WriteFileAtomically(path, SceneGraphJson(graph).dump(1) + "\n");
}

namespace {

/// Reads "components" into `f`. Adds the node names to `nodes`.
void ReadComponents(const Field& root, SceneGraphFile& f, std::set<std::string>& nodes) {
  const Field comps = root["components"];
  for (size_t i = 0, n = comps.ArraySize(); i < n; ++i) {
    const Field jc = comps.At(i);
    SceneGraphComponent c;
    c.id = jc["id"].Int();
    c.label = jc["label"].Enum<SemanticClass>();
    if (c.label != SemanticClass::kWall && c.label != SemanticClass::kFloor) {
      jc["label"].Fail("expected \"wall\" or \"floor\"");
    }
    c.plane_world.normal = jc["normal_world"].Vector3();
    c.plane_world.d = jc["d_world"].Number();
    c.polygon_world = jc["polygon_world"].Points();
    c.centroid_world = jc["centroid_world"].Vector3();
    const Field segs = jc["segments"];
    for (size_t s = 0, ns = segs.ArraySize(); s < ns; ++s) {
      c.segments_world.push_back(segs.At(s)["polygon_world"].Points());
      c.segment_observations.push_back(segs.At(s)["observations"].Int(0));
    }
    c.observations = jc["observations"].Int(0);
    c.missed = jc["missed"].Int(0);
    c.first_frame = jc["first_frame"].Size();
    c.last_frame = jc["last_frame"].Size();
    c.keyframes = jc["keyframes"].Ints(0);
    if (!nodes.insert(NodeName(NodeKind::kComponent, c.id)).second) jc["id"].Fail("duplicate id");
    f.components.push_back(std::move(c));
  }
}

/// Reads "rooms" into `f`. Adds the node names to `nodes`.
void ReadRooms(const Field& root, SceneGraphFile& f, std::set<std::string>& nodes) {
  const Field rooms = root["rooms"];
  for (size_t i = 0, n = rooms.ArraySize(); i < n; ++i) {
    const Field jr = rooms.At(i);
    mapping::Room r;
    r.id = jr["id"].Int();
    r.type = jr["type"].Enum<mapping::SpaceType>();
    r.wall_ids = jr["walls"].Ints();
    r.floor_id = jr["floor"].Int(-1);
    r.center_world = jr["center_world"].Vector3();
    r.polygon_world = jr["polygon_world"].Points();
    if (!nodes.insert(NodeName(NodeKind::kRoom, r.id)).second) jr["id"].Fail("duplicate id");
    f.rooms.push_back(std::move(r));
  }
}

/// Reads "doors" into `f`. Adds the node names to `nodes`.
void ReadDoors(const Field& root, SceneGraphFile& f, std::set<std::string>& nodes) {
  const Field doors = root["doors"];
  for (size_t i = 0, n = doors.ArraySize(); i < n; ++i) {
    const Field jd = doors.At(i);
    mapping::Door d;
    d.id = jd["id"].Int();
    d.wall_id = jd["wall"].Int(-1);
    d.space_ids = jd["spaces"].Ints();
    d.center_world = jd["center_world"].Vector3();
    d.width_m = jd["width_m"].Number();
    if (!nodes.insert(NodeName(NodeKind::kDoor, d.id)).second) jd["id"].Fail("duplicate id");
    f.doors.push_back(std::move(d));
  }
}

/// Reads "keyframes" into `f`. Adds the node names to `nodes`.
void ReadKeyframes(const Field& root, SceneGraphFile& f, std::set<std::string>& nodes) {
  const Field kfs = root["keyframes"];
  for (size_t i = 0, n = kfs.ArraySize(); i < n; ++i) {
    const Field jk = kfs.At(i);
    if (jk["id"].Size() != i) jk["id"].Fail("expected the keyframe's index " + std::to_string(i));
    mapping::Keyframe k;
    k.frame = jk["frame"].Size();
    k.timestamp = jk["timestamp"].Number();
    const Field jt = jk["T_world_camera"];
    if (jt.ArraySize() != 16) jt.Fail("expected 16 numbers (row-major 4x4)");
    Eigen::Matrix4d m;
    for (int e = 0; e < 16; ++e) m(e / 4, e % 4) = jt.At(static_cast<size_t>(e)).Number();
    k.T_world_camera.matrix() = m;
    nodes.insert(NodeName(NodeKind::kKeyframe, static_cast<int>(i)));
    f.keyframes.push_back(k);
  }
}

/// Reads "storeys" into `f`. Adds the node names to `nodes`.
void ReadStoreys(const Field& root, SceneGraphFile& f, std::set<std::string>& nodes) {
  const Field storeys = root["storeys"];
  for (size_t i = 0, n = storeys.ArraySize(); i < n; ++i) {
    const Field js = storeys.At(i);
    scene_graph::Storey s;
    s.id = js["id"].Int();
    s.height_m = js["height_m"].Number();
    s.floor_ids = js["floors"].Ints();
    s.room_ids = js["rooms"].Ints();
    if (!nodes.insert(NodeName(NodeKind::kStorey, s.id)).second) js["id"].Fail("duplicate id");
    f.storeys.push_back(std::move(s));
  }
}

/// Reads "edges" into `f`; every end must be one of `nodes`.
void ReadEdges(const Field& root, SceneGraphFile& f, const std::set<std::string>& nodes) {
  const Field edges = root["edges"];
  for (size_t i = 0, n = edges.ArraySize(); i < n; ++i) {
    const Field je = edges.At(i);
    scene_graph::Edge e;
    e.source = je["source"].String();
    e.target = je["target"].String();
    e.type = je["type"].Enum<EdgeType>();
    if (!nodes.count(e.source)) je["source"].Fail("'" + e.source + "' is not a node of the file");
    if (!nodes.count(e.target)) je["target"].Fail("'" + e.target + "' is not a node of the file");
    if (e.type == EdgeType::kAdjacentTo) e.door_id = je["door"].Int(-1);
    f.edges.push_back(std::move(e));
  }
}

}  // namespace

SceneGraphFile ReadSceneGraphJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "missing or unreadable scene graph (scene_graph.json)");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
  const Field root{doc, "", path};
  if (!doc.is_object()) root.Fail("expected a JSON object");
  if (root["format"].String() != "strux-scene-graph") {
    Field{doc["format"], "format", path}.Fail("expected \"strux-scene-graph\"");
  }
  if (root["version"].Int() != kSceneGraphJsonVersion) {
    Field{doc["version"], "version", path}.Fail("unsupported version (expected " +
                                                std::to_string(kSceneGraphJsonVersion) + ")");
  }
  SceneGraphFile f;
  f.up_world = root["up_world"].Vector3();

  std::set<std::string> nodes;
  ReadComponents(root, f, nodes);
  ReadRooms(root, f, nodes);
  ReadDoors(root, f, nodes);
  ReadKeyframes(root, f, nodes);
  ReadStoreys(root, f, nodes);
  ReadEdges(root, f, nodes);
  return f;
}

void WriteSceneGraphGraphml(const SceneGraph& g, const std::string& path) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\"\n"
      << "    xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
      << "    xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
         "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n";
  // Keys: every attribute is declared once with its type (networkx and Gephi need the types).
  const std::vector<std::array<const char*, 3>> node_keys = {
      {"kind", "string", "node"},      {"label", "string", "node"}, {"layer", "int", "node"},
      {"x", "double", "node"},         {"y", "double", "node"},     {"z", "double", "node"},
      {"observations", "int", "node"}, {"frame", "long", "node"},   {"timestamp", "double", "node"},
      {"height_m", "double", "node"},  {"type", "string", "edge"},  {"door", "int", "edge"}};
  for (const auto& [name, type, domain] : node_keys) {
    out << "  <key id=\"" << name << "\" for=\"" << domain << "\" attr.name=\"" << name
        << "\" attr.type=\"" << type << "\"/>\n";
  }
  out << "  <graph id=\"strux_scene_graph\" edgedefault=\"directed\">\n";
  const int kf_layer = scene_graph::LayerOf(NodeKind::kKeyframe);
  for (size_t i = 0; i < g.keyframes.size(); ++i) {
    const auto& k = g.keyframes[i];
    out << NodeXml(NodeName(NodeKind::kKeyframe, static_cast<int>(i)), "keyframe", "keyframe",
                   kf_layer, k.T_world_camera.translation())
               .Data("frame", std::to_string(k.frame))
               .Data("timestamp", Num(k.timestamp))
               .Done();
  }
  for (const auto& c : g.components) {
    out << NodeXml(NodeName(NodeKind::kComponent, c.id), "component", ToString(c.label),
                   scene_graph::LayerOf(NodeKind::kComponent), ComponentAnchor(c))
               .Data("observations", std::to_string(c.observations))
               .Done();
  }
  for (const auto& r : g.rooms) {
    out << NodeXml(NodeName(NodeKind::kRoom, r.id), "room", ToString(r.type),
                   scene_graph::LayerOf(NodeKind::kRoom), r.center_world)
               .Done();
  }
  for (const auto& d : g.doors) {
    out << NodeXml(NodeName(NodeKind::kDoor, d.id), "door", "door",
                   scene_graph::LayerOf(NodeKind::kDoor), d.center_world)
               .Done();
  }
  for (const auto& s : g.storeys) {
    out << NodeXml(NodeName(NodeKind::kStorey, s.id), "storey", "storey",
                   scene_graph::LayerOf(NodeKind::kStorey), StoreyAnchor(g, s))
               .Data("height_m", Num(s.height_m))
               .Done();
  }
  for (size_t i = 0; i < g.edges.size(); ++i) {
    const auto& e = g.edges[i];
    out << "    <edge id=\"e" << i << "\" source=\"" << XmlEscape(e.source) << "\" target=\""
        << XmlEscape(e.target) << "\">\n"
        << "      <data key=\"type\">" << ToString(e.type) << "</data>\n";
    if (e.type == EdgeType::kAdjacentTo) {
      out << "      <data key=\"door\">" << e.door_id << "</data>\n";
    }
    out << "    </edge>\n";
  }
  out << "  </graph>\n</graphml>\n";
  WriteFileAtomically(path, out.str());
}

void WriteMapPly(const SceneGraph& g, const std::string& path) {
  std::ostringstream verts, faces;
  size_t num_verts = 0, num_faces = 0;
  for (const auto& c : g.components) {
    const scene_graph::Rgb rgb = scene_graph::ClassColor(c.label);
    const std::string colour = std::to_string(rgb.r) + " " + std::to_string(rgb.g) + " " +
                               std::to_string(rgb.b) + " " + std::to_string(c.id);
    for (const auto& seg : c.segments) {
      const auto tris = scene_graph::TriangulatePolygon(seg.polygon_plane);
      if (tris.empty()) continue;
      const auto world = scene_graph::PlaneToWorld(c.basis, seg.polygon_plane);
      for (const auto& p : world) {
        verts << NumF(p.x()) << ' ' << NumF(p.y()) << ' ' << NumF(p.z()) << ' ' << colour << '\n';
      }
      for (const auto& t : tris) {
        faces << "3 " << num_verts + static_cast<size_t>(t[0]) << ' '
              << num_verts + static_cast<size_t>(t[1]) << ' '
              << num_verts + static_cast<size_t>(t[2]) << ' ' << colour << '\n';
      }
      num_verts += world.size();
      num_faces += tris.size();
    }
  }
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\n"
      << "comment strux map: building components (walls, floors) coloured by class\n"
      << "element vertex " << num_verts << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property int component\n"
      << "element face " << num_faces << "\n"
      << "property list uchar int vertex_indices\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property int component\n"
      << "end_header\n"
      << verts.str() << faces.str();
  WriteFileAtomically(path, out.str());
}

}  // namespace strux::io
