// Scene-graph exports: scene_graph.json (documented fields, round trip, reader errors),
// scene_graph.graphml (through a real GraphML parser) and map.ply (header and counts).
#include "io/scene_graph_io.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/io/fixtures.hpp"
#include "tests/scene_graph/fixture.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using scene_graph::SceneGraph;
using strux::testing::Slurp;
using strux::testing::TempDir;
using strux::testing::TwoSpacesMap;

std::vector<std::string> Keys(const json& j) {
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  return keys;
}

bool IsVec3(const json& j) {
  return j.is_array() && j.size() == 3 && j[0].is_number() && j[1].is_number() && j[2].is_number();
}

bool IsPolygon(const json& j) {
  if (!j.is_array()) return false;
  for (const auto& p : j) {
    if (!IsVec3(p)) return false;
  }
  return true;
}

bool IsIntArray(const json& j) {
  if (!j.is_array()) return false;
  for (const auto& v : j) {
    if (!v.is_number_integer()) return false;
  }
  return true;
}

/// Equality of what the file holds (exact: the JSON writer keeps doubles round-trip exact).
void ExpectSameFile(const SceneGraphFile& a, const SceneGraphFile& b) {
  EXPECT_EQ(a.up_world, b.up_world);
  ASSERT_EQ(a.components.size(), b.components.size());
  for (size_t i = 0; i < a.components.size(); ++i) {
    const auto &x = a.components[i], &y = b.components[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.label, y.label);
    EXPECT_EQ(x.plane_world.normal, y.plane_world.normal);
    EXPECT_EQ(x.plane_world.d, y.plane_world.d);
    EXPECT_EQ(x.polygon_world, y.polygon_world);
    EXPECT_EQ(x.centroid_world, y.centroid_world);
    EXPECT_EQ(x.segments_world, y.segments_world);
    EXPECT_EQ(x.segment_observations, y.segment_observations);
    EXPECT_EQ(x.observations, y.observations);
    EXPECT_EQ(x.missed, y.missed);
    EXPECT_EQ(x.first_frame, y.first_frame);
    EXPECT_EQ(x.last_frame, y.last_frame);
    EXPECT_EQ(x.keyframes, y.keyframes);
  }
  ASSERT_EQ(a.rooms.size(), b.rooms.size());
  for (size_t i = 0; i < a.rooms.size(); ++i) {
    const auto &x = a.rooms[i], &y = b.rooms[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.wall_ids, y.wall_ids);
    EXPECT_EQ(x.floor_id, y.floor_id);
    EXPECT_EQ(x.center_world, y.center_world);
    EXPECT_EQ(x.polygon_world, y.polygon_world);
  }
  ASSERT_EQ(a.doors.size(), b.doors.size());
  for (size_t i = 0; i < a.doors.size(); ++i) {
    const auto &x = a.doors[i], &y = b.doors[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.wall_id, y.wall_id);
    EXPECT_EQ(x.space_ids, y.space_ids);
    EXPECT_EQ(x.center_world, y.center_world);
    EXPECT_EQ(x.width_m, y.width_m);
  }
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (size_t i = 0; i < a.keyframes.size(); ++i) {
    EXPECT_EQ(a.keyframes[i].frame, b.keyframes[i].frame);
    EXPECT_EQ(a.keyframes[i].timestamp, b.keyframes[i].timestamp);
    EXPECT_EQ(a.keyframes[i].T_world_camera.matrix(), b.keyframes[i].T_world_camera.matrix());
  }
  EXPECT_EQ(a.storeys, b.storeys);
  EXPECT_EQ(a.edges, b.edges);
}

TEST(SceneGraphJson, HasEveryDocumentedField) {
  TempDir tmp("sg");
  const SceneGraph g = TwoSpacesMap().Build();
  const std::string path = tmp.str() + "/out/scene_graph.json";
  WriteSceneGraphJson(g, path);
  EXPECT_FALSE(fs::exists(path + ".partial"));
  const json j = json::parse(Slurp(path));
  EXPECT_EQ(Keys(j), (std::vector<std::string>{"format", "version", "up_world", "components",
                                               "rooms", "doors", "keyframes", "storeys", "edges"}));
  EXPECT_EQ(j["format"], "strux-scene-graph");
  EXPECT_EQ(j["version"], 1);
  EXPECT_TRUE(IsVec3(j["up_world"]));
  ASSERT_EQ(j["components"].size(), 8u);
  for (const auto& c : j["components"]) {
    EXPECT_EQ(Keys(c),
              (std::vector<std::string>{"id", "label", "normal_world", "d_world", "polygon_world",
                                        "centroid_world", "segments", "observations", "missed",
                                        "first_frame", "last_frame", "keyframes"}));
    EXPECT_TRUE(c["id"].is_number_integer());
    EXPECT_TRUE(c["label"] == "wall" || c["label"] == "floor");
    EXPECT_TRUE(IsVec3(c["normal_world"]));
    EXPECT_TRUE(c["d_world"].is_number());
    EXPECT_TRUE(IsPolygon(c["polygon_world"]));
    EXPECT_GE(c["polygon_world"].size(), 3u);
    EXPECT_TRUE(IsVec3(c["centroid_world"]));
    for (const auto& s : c["segments"]) {
      EXPECT_EQ(Keys(s), (std::vector<std::string>{"polygon_world", "observations"}));
      EXPECT_TRUE(IsPolygon(s["polygon_world"]));
    }
    for (const char* k : {"observations", "missed", "first_frame", "last_frame"}) {
      EXPECT_TRUE(c[k].is_number_integer()) << k;
    }
    EXPECT_TRUE(IsIntArray(c["keyframes"]));
  }
  // Planes as in components.jsonl: every polygon vertex on n . p + d = 0.
  for (const auto& c : j["components"]) {
    const Eigen::Vector3d n(c["normal_world"][0], c["normal_world"][1], c["normal_world"][2]);
    for (const auto& p : c["polygon_world"]) {
      EXPECT_NEAR(n.dot(Eigen::Vector3d(p[0], p[1], p[2])) + c["d_world"].get<double>(), 0.0, 1e-9);
    }
  }
  ASSERT_EQ(j["rooms"].size(), 2u);
  for (const auto& r : j["rooms"]) {
    EXPECT_EQ(Keys(r), (std::vector<std::string>{"id", "type", "walls", "floor", "center_world",
                                                 "polygon_world"}));
    EXPECT_TRUE(r["type"] == "room" || r["type"] == "corridor");
    EXPECT_TRUE(IsIntArray(r["walls"]));
    EXPECT_TRUE(r["floor"].is_number_integer());
    EXPECT_TRUE(IsVec3(r["center_world"]));
    EXPECT_TRUE(IsPolygon(r["polygon_world"]));
  }
  EXPECT_EQ(j["rooms"][1]["type"], "corridor");
  ASSERT_EQ(j["doors"].size(), 2u);
  for (const auto& d : j["doors"]) {
    EXPECT_EQ(Keys(d),
              (std::vector<std::string>{"id", "wall", "spaces", "center_world", "width_m"}));
    EXPECT_TRUE(IsIntArray(d["spaces"]));
    EXPECT_TRUE(d["width_m"].is_number());
  }
  ASSERT_EQ(j["keyframes"].size(), 6u);
  for (const auto& k : j["keyframes"]) {
    EXPECT_EQ(Keys(k), (std::vector<std::string>{"id", "frame", "timestamp", "T_world_camera"}));
    ASSERT_EQ(k["T_world_camera"].size(), 16u);
    EXPECT_EQ(k["T_world_camera"][15], 1.0);  // row-major: last row 0 0 0 1
  }
  EXPECT_EQ(j["keyframes"][3]["T_world_camera"][3], 5.0);  // x translation at row 0, column 3
  ASSERT_EQ(j["storeys"].size(), 2u);
  EXPECT_EQ(Keys(j["storeys"][0]), (std::vector<std::string>{"id", "height_m", "floors", "rooms"}));
  EXPECT_EQ(j["edges"].size(), g.edges.size());
  std::map<std::string, int> types;
  for (const auto& e : j["edges"]) {
    types[e["type"]]++;
    const bool adjacent = e["type"] == "adjacent_to";
    const std::vector<std::string> keys =
        adjacent ? std::vector<std::string>{"source", "target", "type", "door"}
                 : std::vector<std::string>{"source", "target", "type"};
    EXPECT_EQ(Keys(e), keys);
    EXPECT_TRUE(scene_graph::ParseNodeName(e["source"]).has_value());
    EXPECT_TRUE(scene_graph::ParseNodeName(e["target"]).has_value());
  }
  EXPECT_EQ(types.size(), 4u);
  EXPECT_EQ(types["adjacent_to"], 1);
}

TEST(SceneGraphJson, RoundTripsExactly) {
  TempDir tmp("sg");
  const SceneGraph g = TwoSpacesMap().Build();
  const std::string path = tmp.str() + "/scene_graph.json";
  WriteSceneGraphJson(g, path);
  ExpectSameFile(ReadSceneGraphJson(path), ToSceneGraphFile(g));
  // Writing over an earlier file replaces it.
  WriteSceneGraphJson(scene_graph::BuildSceneGraph({}, {}, {}, Eigen::Vector3d::UnitZ()), path);
  EXPECT_TRUE(ReadSceneGraphJson(path).components.empty());
}

TEST(SceneGraphJson, EmptyMapIsAnEmptyValidGraph) {
  TempDir tmp("sg");
  const SceneGraph g = scene_graph::BuildSceneGraph({}, {}, {}, Eigen::Vector3d::UnitZ());
  const std::string path = tmp.str() + "/scene_graph.json";
  WriteSceneGraphJson(g, path);
  const json j = json::parse(Slurp(path));
  for (const char* k : {"components", "rooms", "doors", "keyframes", "storeys", "edges"}) {
    EXPECT_TRUE(j[k].is_array() && j[k].empty()) << k;
  }
  const SceneGraphFile f = ReadSceneGraphJson(path);
  EXPECT_TRUE(f.components.empty() && f.rooms.empty() && f.edges.empty());
  EXPECT_EQ(f.up_world, Eigen::Vector3d::UnitZ());
}

/// Writes `j` to DIR/bad.json and returns the reader's error message ("" when it did not throw).
std::string ReadError(const TempDir& tmp, const json& j) {
  const std::string path = tmp.str() + "/bad.json";
  strux::testing::WriteText(path, j.dump());
  try {
    ReadSceneGraphJson(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path);
    return e.problem();
  }
  return "";
}

TEST(SceneGraphJson, ReaderErrorsNameTheFileAndTheField) {
  TempDir tmp("sg");
  const json good = SceneGraphJson(TwoSpacesMap().Build());
  EXPECT_EQ(ReadError(tmp, good), "");
  try {
    ReadSceneGraphJson(tmp.str() + "/missing.json");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos);
  }
  strux::testing::WriteText(tmp.str() + "/garbage.json", "{\"components\": [");
  EXPECT_THROW(ReadSceneGraphJson(tmp.str() + "/garbage.json"), InputError);

  json j = good;
  j["components"][2].erase("normal_world");
  EXPECT_EQ(ReadError(tmp, j), "components[2].normal_world: missing field");
  j = good;
  j["components"][0]["normal_world"] = {1, 2};
  EXPECT_EQ(ReadError(tmp, j), "components[0].normal_world: expected an array of 3 numbers");
  j = good;
  j["components"][1]["label"] = "ceiling";
  EXPECT_EQ(ReadError(tmp, j), "components[1].label: expected \"wall\" or \"floor\"");
  j = good;
  j["rooms"][0]["type"] = "hall";
  EXPECT_NE(ReadError(tmp, j).find("rooms[0].type: unknown value 'hall'"), std::string::npos);
  j = good;
  j["keyframes"][1]["T_world_camera"].erase(0);
  EXPECT_EQ(ReadError(tmp, j), "keyframes[1].T_world_camera: expected 16 numbers (row-major 4x4)");
  j = good;
  j["edges"][0]["target"] = "keyframe:77";
  EXPECT_EQ(ReadError(tmp, j), "edges[0].target: 'keyframe:77' is not a node of the file");
  j = good;
  j["version"] = 2;
  EXPECT_EQ(ReadError(tmp, j), "version: unsupported version (expected 1)");
  j = good;
  j.erase("up_world");
  EXPECT_EQ(ReadError(tmp, j), "up_world: missing field");
  j = good;
  j["doors"][0]["width_m"] = "wide";
  EXPECT_EQ(ReadError(tmp, j), "doors[0].width_m: expected a number");
}

TEST(SceneGraphJson, WritesAllOrNothing) {
  TempDir tmp("sg");
  const SceneGraph g = TwoSpacesMap().Build();
  // The final name is taken by a folder: the rename fails, and no partial file stays behind.
  const std::string path = tmp.Sub("scene_graph.json");
  strux::testing::WriteText(path + "/keep", "x");
  EXPECT_THROW(WriteSceneGraphJson(g, path), InputError);
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_TRUE(fs::is_directory(path));
}

/// Runs a Python script on `file` and returns its stdout ("" when python3 is missing).
std::string RunPython(const TempDir& tmp, const std::string& script, const std::string& file) {
  if (std::system("python3 -c 'import xml.etree.ElementTree' >/dev/null 2>&1") != 0) return "";
  const std::string py = tmp.str() + "/check.py", out = tmp.str() + "/check.out";
  strux::testing::WriteText(py, script);
  const std::string cmd = "python3 '" + py + "' '" + file + "' >'" + out + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string text = Slurp(out);
  EXPECT_EQ(rc, 0) << text;
  return text;
}

// Counts nodes and edges (per type) with networkx when it is installed, else with the standard
// library's XML parser, checking the GraphML structure on the way.
constexpr const char* kGraphmlCheck = R"py(
import sys, collections
path = sys.argv[1]
try:
    import networkx as nx
    g = nx.read_graphml(path)
    assert g.is_directed()
    types = collections.Counter(d["type"] for _, _, d in g.edges(data=True))
    kinds = collections.Counter(d["kind"] for _, d in g.nodes(data=True))
    obs = g.nodes["component:1"]["observations"]
    assert isinstance(obs, int), type(obs)
    layer_ok = all(isinstance(d["layer"], int) for _, d in g.nodes(data=True))
    assert layer_ok
    parser = "networkx"
    nodes, edges = g.number_of_nodes(), g.number_of_edges()
except ImportError:
    import xml.etree.ElementTree as ET
    ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
    root = ET.parse(path).getroot()
    graph = root.find("g:graph", ns)
    keys = {k.get("id"): k.get("attr.name") for k in root.findall("g:key", ns)}
    def data(el):
        return {keys[d.get("key")]: d.text for d in el.findall("g:data", ns)}
    node_els = graph.findall("g:node", ns)
    ids = {n.get("id") for n in node_els}
    edge_els = graph.findall("g:edge", ns)
    for e in edge_els:
        assert e.get("source") in ids and e.get("target") in ids
    types = collections.Counter(data(e)["type"] for e in edge_els)
    kinds = collections.Counter(data(n)["kind"] for n in node_els)
    parser = "etree"
    nodes, edges = len(node_els), len(edge_els)
print(nodes, edges, " ".join("%s=%d" % kv for kv in sorted(types.items())),
      " ".join("%s=%d" % kv for kv in sorted(kinds.items())), parser)
)py";

TEST(SceneGraphGraphml, ParsesWithTheRightNodesAndEdges) {
  TempDir tmp("sg");
  const SceneGraph g = TwoSpacesMap().Build();
  const std::string path = tmp.str() + "/scene_graph.graphml";
  WriteSceneGraphGraphml(g, path);
  EXPECT_FALSE(fs::exists(path + ".partial"));
  const std::string out = RunPython(tmp, kGraphmlCheck, path);
  if (out.empty()) GTEST_SKIP() << "python3 is not installed: GraphML not parsed";
  std::istringstream in(out);
  int nodes = -1, edges = -1;
  std::string types, kinds_a, kinds_b;
  in >> nodes >> edges;
  const auto n = scene_graph::CountNodes(g);
  EXPECT_EQ(nodes, n.keyframe + n.component + n.room + n.door + n.storey) << out;
  EXPECT_EQ(edges, n.edge) << out;
  EXPECT_NE(out.find("adjacent_to=1 bounds=10 contains=7 observed_in="), std::string::npos) << out;
  EXPECT_NE(out.find("component=8 door=2 keyframe=6 room=2 storey=2"), std::string::npos) << out;
}

TEST(SceneGraphGraphml, EmptyGraphIsValid) {
  TempDir tmp("sg");
  const std::string path = tmp.str() + "/scene_graph.graphml";
  WriteSceneGraphGraphml(scene_graph::BuildSceneGraph({}, {}, {}, Eigen::Vector3d::UnitZ()), path);
  // networkx cannot index a missing node in the script's attribute check; use the XML parser.
  const std::string script =
      "import sys, xml.etree.ElementTree as ET\n"
      "ns = {'g': 'http://graphml.graphdrawing.org/xmlns'}\n"
      "g = ET.parse(sys.argv[1]).getroot().find('g:graph', ns)\n"
      "print(len(g.findall('g:node', ns)), len(g.findall('g:edge', ns)))\n";
  const std::string out = RunPython(tmp, script, path);
  if (out.empty()) GTEST_SKIP() << "python3 is not installed: GraphML not parsed";
  EXPECT_EQ(out, "0 0\n");
}

struct PlyFile {
  std::vector<std::string> header;
  size_t vertices = 0, faces = 0;
  std::vector<std::string> body;
};

PlyFile ReadPly(const std::string& path) {
  PlyFile ply;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    ply.header.push_back(line);
    std::istringstream s(line);
    std::string a, b;
    size_t n = 0;
    if (s >> a >> b >> n && a == "element") (b == "vertex" ? ply.vertices : ply.faces) = n;
    if (line == "end_header") break;
  }
  while (std::getline(in, line)) ply.body.push_back(line);
  return ply;
}

TEST(MapPly, HeaderCountsAndClassColours) {
  TempDir tmp("sg");
  const SceneGraph g = TwoSpacesMap().Build();
  const std::string path = tmp.str() + "/map.ply";
  WriteMapPly(g, path);
  EXPECT_FALSE(fs::exists(path + ".partial"));
  const PlyFile ply = ReadPly(path);
  ASSERT_GE(ply.header.size(), 3u);
  EXPECT_EQ(ply.header[0], "ply");
  EXPECT_EQ(ply.header[1], "format ascii 1.0");
  EXPECT_EQ(ply.header.back(), "end_header");
  const std::vector<std::string> props = {"property float x",
                                          "property float y",
                                          "property float z",
                                          "property uchar red",
                                          "property uchar green",
                                          "property uchar blue",
                                          "property int component",
                                          "property list uchar int "
                                          "vertex_indices"};
  for (const auto& p : props) {
    EXPECT_NE(std::find(ply.header.begin(), ply.header.end(), p), ply.header.end()) << p;
  }
  // Every segment polygon: its own vertices, n - 2 triangles. The step floor is an L (6).
  size_t verts = 0, tris = 0;
  for (const auto& c : g.components) {
    for (const auto& s : c.segments) {
      verts += s.polygon_plane.size();
      tris += s.polygon_plane.size() - 2;
    }
  }
  EXPECT_EQ(ply.vertices, verts);
  EXPECT_EQ(ply.faces, tris);
  ASSERT_EQ(ply.body.size(), verts + tris);
  int wall_faces = 0, floor_faces = 0;
  for (size_t i = verts; i < ply.body.size(); ++i) {
    std::istringstream s(ply.body[i]);
    int n = 0, a = 0, b = 0, c = 0, r = 0, gr = 0, bl = 0, id = 0;
    s >> n >> a >> b >> c >> r >> gr >> bl >> id;
    ASSERT_TRUE(s) << ply.body[i];
    EXPECT_EQ(n, 3);
    for (const int v : {a, b, c}) EXPECT_LT(static_cast<size_t>(v), verts);
    if (r == 80 && gr == 130 && bl == 200) ++wall_faces;
    if (r == 210 && gr == 170 && bl == 100) ++floor_faces;
  }
  EXPECT_EQ(wall_faces, 2 * 6);       // 5 walls, the partition in two pieces
  EXPECT_EQ(floor_faces, 2 + 4 + 2);  // main floor, the L step, the mezzanine
  // Vertex lines: x y z r g b component, on their component's plane.
  std::istringstream first(ply.body[0]);
  double x = 0, y = 0, z = 0;
  first >> x >> y >> z;
  EXPECT_TRUE(first);
}

TEST(MapPly, EmptyMapHasNoElements) {
  TempDir tmp("sg");
  const std::string path = tmp.str() + "/map.ply";
  WriteMapPly(scene_graph::BuildSceneGraph({}, {}, {}, Eigen::Vector3d::UnitZ()), path);
  const PlyFile ply = ReadPly(path);
  EXPECT_EQ(ply.vertices, 0u);
  EXPECT_EQ(ply.faces, 0u);
  EXPECT_TRUE(ply.body.empty());
  EXPECT_EQ(ply.header.back(), "end_header");
}

}  // namespace
}  // namespace strux::io
