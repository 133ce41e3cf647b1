#include "synth/scene_io.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>

#include "io/config_yaml.hpp"
#include "io/errors.hpp"

namespace strux::synth {

namespace {

/// Parse error carrying the YAML line of the offending node.
struct ParseError {
  std::string message;
  int line;
};

[[noreturn]] void Bad(const YAML::Node& n, const std::string& msg) {
  throw ParseError{msg, n.Mark().line >= 0 ? n.Mark().line + 1 : -1};
}

void CheckKeys(const YAML::Node& n, const std::string& what, const std::set<std::string>& keys) {
  if (!n.IsMap()) Bad(n, what + " must be a mapping");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) Bad(kv.first, what + ": keys must be names");
    const std::string k = kv.first.Scalar();
    if (!keys.count(k)) {
      std::string valid;
      for (const auto& x : keys) valid += (valid.empty() ? "" : ", ") + x;
      Bad(kv.first, what + ": unknown key '" + k + "' (valid: " + valid + ")");
    }
  }
}

double Num(const YAML::Node& n, const std::string& what) {
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    Bad(n, what + " must be a number");
  }
}

/// A whole number in [lo, hi] (checked before any cast: a double outside the target type's range
/// is undefined behaviour; fuzz_scene found `segments: 2e83`).
double Whole(const YAML::Node& n, const std::string& what, double lo, double hi) {
  const double v = Num(n, what);
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    std::ostringstream ss;
    ss.precision(17);
    ss << what << " must be a whole number in " << lo << ".." << hi << ", got " << v;
    Bad(n, ss.str());
  }
  return v;
}

template <int D>
Eigen::Matrix<double, D, 1> Vec(const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence() || n.size() != D)
    Bad(n, what + " must be a list of " + std::to_string(D) + " numbers");
  Eigen::Matrix<double, D, 1> v;
  for (int i = 0; i < D; ++i) v[i] = Num(n[i], what);
  return v;
}

std::vector<Eigen::Vector2d> Poly(const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence()) Bad(n, what + " must be a list of [x, y] points");
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : n) out.push_back(Vec<2>(p, what));
  return out;
}

template <typename E>
E Enum(const YAML::Node& n, const std::string& what) {
  try {
    return FromString<E>(n.as<std::string>());
  } catch (const std::invalid_argument& e) {
    Bad(n, what + ": " + e.what());
  }
}

/// True when `s` is valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool IsUtf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80           ? 0
                  : (c >> 5) == 0x6  ? 1
                  : (c >> 4) == 0xE  ? 2
                  : (c >> 3) == 0x1E ? 3
                                     : -1;
    if (n < 0 || i + static_cast<size_t>(n) >= s.size()) return false;
    uint32_t cp = n == 0 ? c : c & (0x3F >> n);
    for (int k = 1; k <= n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b >> 6) != 0x2) return false;
      cp = (cp << 6) | (b & 0x3F);
    }
    static constexpr uint32_t kMin[4] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

std::string Str(const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) Bad(n, what + " must be a string");
  // Names end up in scene.json, which must be UTF-8 (nlohmann::json refuses to write others).
  if (!IsUtf8(n.Scalar())) Bad(n, what + " must be UTF-8 text, found invalid byte sequences");
  return n.as<std::string>();
}

SceneDescription FromYaml(const YAML::Node& root) {
  SceneDescription d;
  CheckKeys(root, "scene",
            {"name", "seed", "ceiling_height_m", "walls", "rooms", "boxes", "waypoints",
             "waypoints_loop"});
  if (root["name"]) d.name = Str(root["name"], "name");
  // 2^53: the largest range in which every whole double is exact.
  if (root["seed"])
    d.seed = static_cast<uint64_t>(Whole(root["seed"], "seed", 0, 9007199254740992.0));
  if (root["ceiling_height_m"])
    d.ceiling_height_m = Num(root["ceiling_height_m"], "ceiling_height_m");
  if (const auto rooms = root["rooms"]) {
    if (!rooms.IsSequence()) Bad(rooms, "rooms must be a list");
    for (size_t i = 0; i < rooms.size(); ++i) {
      const auto r = rooms[i];
      const std::string w = "rooms[" + std::to_string(i) + "]";
      CheckKeys(r, w, {"name", "type", "floor", "floor_material", "floor_color", "ceiling_color"});
      RoomSpec rs;
      if (r["name"]) rs.name = Str(r["name"], w + ".name");
      if (r["type"]) rs.type = Str(r["type"], w + ".type");
      if (!r["floor"]) Bad(r, w + " has no floor polygon");
      rs.floor = Poly(r["floor"], w + ".floor");
      if (r["floor_material"])
        rs.floor_material = Enum<Material>(r["floor_material"], w + ".floor_material");
      if (r["floor_color"]) rs.floor_color = Vec<3>(r["floor_color"], w + ".floor_color");
      if (r["ceiling_color"]) rs.ceiling_color = Vec<3>(r["ceiling_color"], w + ".ceiling_color");
      d.rooms.push_back(rs);
    }
  }
  if (const auto walls = root["walls"]) {
    if (!walls.IsSequence()) Bad(walls, "walls must be a list");
    for (size_t i = 0; i < walls.size(); ++i) {
      const auto n = walls[i];
      const std::string w = "walls[" + std::to_string(i) + "]";
      CheckKeys(n, w, {"from", "to", "arc", "height_m", "material", "color", "openings"});
      WallSpec ws;
      if (n["arc"]) {
        const auto a = n["arc"];
        CheckKeys(a, w + ".arc", {"center", "radius_m", "start_deg", "end_deg", "segments"});
        ws.is_arc = true;
        if (!a["center"] || !a["radius_m"]) Bad(a, w + ".arc needs center and radius_m");
        ws.arc_center = Vec<2>(a["center"], w + ".arc.center");
        ws.arc_radius_m = Num(a["radius_m"], w + ".arc.radius_m");
        if (a["start_deg"]) ws.arc_start_deg = Num(a["start_deg"], w + ".arc.start_deg");
        if (a["end_deg"]) ws.arc_end_deg = Num(a["end_deg"], w + ".arc.end_deg");
        if (a["segments"])
          ws.arc_segments = static_cast<int>(Whole(a["segments"], w + ".arc.segments", 2, 512));
      } else {
        if (!n["from"] || !n["to"]) Bad(n, w + " needs from and to (or arc)");
        ws.from = Vec<2>(n["from"], w + ".from");
        ws.to = Vec<2>(n["to"], w + ".to");
      }
      if (n["height_m"]) ws.height_m = Num(n["height_m"], w + ".height_m");
      if (n["material"]) ws.material = Enum<Material>(n["material"], w + ".material");
      if (n["color"]) ws.color = Vec<3>(n["color"], w + ".color");
      if (const auto ops = n["openings"]) {
        if (!ops.IsSequence()) Bad(ops, w + ".openings must be a list");
        for (size_t k = 0; k < ops.size(); ++k) {
          const auto o = ops[k];
          const std::string ow = w + ".openings[" + std::to_string(k) + "]";
          CheckKeys(o, ow, {"type", "offset_m", "width_m", "bottom_m", "top_m"});
          WallOpening op;
          if (o["type"]) op.type = Str(o["type"], ow + ".type");
          if (op.type == "window") {
            op.bottom_m = 0.9;
            op.top_m = 2.1;
          }
          if (o["offset_m"]) op.offset_m = Num(o["offset_m"], ow + ".offset_m");
          if (o["width_m"]) op.width_m = Num(o["width_m"], ow + ".width_m");
          if (o["bottom_m"]) op.bottom_m = Num(o["bottom_m"], ow + ".bottom_m");
          if (o["top_m"]) op.top_m = Num(o["top_m"], ow + ".top_m");
          ws.openings.push_back(op);
        }
      }
      d.walls.push_back(ws);
    }
  }
  if (const auto boxes = root["boxes"]) {
    if (!boxes.IsSequence()) Bad(boxes, "boxes must be a list");
    for (size_t i = 0; i < boxes.size(); ++i) {
      const auto n = boxes[i];
      const std::string w = "boxes[" + std::to_string(i) + "]";
      CheckKeys(n, w, {"class", "center", "size", "yaw_deg", "material", "color"});
      BoxSpec b;
      if (n["class"]) b.cls = Enum<SemanticClass>(n["class"], w + ".class");
      if (!n["center"] || !n["size"]) Bad(n, w + " needs center and size");
      b.center = Vec<3>(n["center"], w + ".center");
      b.size = Vec<3>(n["size"], w + ".size");
      if (n["yaw_deg"]) b.yaw_deg = Num(n["yaw_deg"], w + ".yaw_deg");
      if (n["material"]) b.material = Enum<Material>(n["material"], w + ".material");
      if (n["color"]) b.color = Vec<3>(n["color"], w + ".color");
      d.boxes.push_back(b);
    }
  }
  if (root["waypoints"]) d.waypoints = Poly(root["waypoints"], "waypoints");
  if (root["waypoints_loop"]) {
    try {
      d.waypoints_loop = root["waypoints_loop"].as<bool>();
    } catch (const YAML::Exception&) {
      Bad(root["waypoints_loop"], "waypoints_loop must be true or false");
    }
  }
  return d;
}

void EmitVec(YAML::Emitter& e, const double* v, int n) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) e << v[i];
  e << YAML::EndSeq;
}

void EmitPoly(YAML::Emitter& e, const std::vector<Eigen::Vector2d>& poly) {
  e << YAML::Flow << YAML::BeginSeq;
  for (const auto& p : poly) EmitVec(e, p.data(), 2);
  e << YAML::EndSeq;
}

}  // namespace

SceneDescription ParseSceneDescription(const std::string& text, const std::string& source) {
  SceneDescription d;
  try {
    const YAML::Node root = YAML::Load(text);
    io::CheckNoDuplicateKeys(root, source);
    if (!root || root.IsNull()) throw io::InputError(source, "empty scene description");
    d = FromYaml(root);
  } catch (const ParseError& e) {
    throw io::InputError(source,
                         (e.line > 0 ? "line " + std::to_string(e.line) + ": " : "") + e.message);
  } catch (const YAML::Exception& e) {
    throw io::InputError(source, std::string("malformed YAML/JSON: ") + e.what());
  }
  try {
    ValidateSceneDescription(d);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(source, e.what());
  }
  return d;
}

SceneDescription LoadSceneDescription(const std::string& path) {
  io::RequireRegularFile(path);
  std::ifstream f(path);
  if (!f) throw io::InputError(path, "cannot open the scene description");
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseSceneDescription(ss.str(), path);
}

std::string DumpSceneDescription(const SceneDescription& d) {
  YAML::Emitter e;
  e.SetDoublePrecision(15);
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << d.name;
  e << YAML::Key << "seed" << YAML::Value << d.seed;
  e << YAML::Key << "ceiling_height_m" << YAML::Value << d.ceiling_height_m;
  e << YAML::Key << "rooms" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : d.rooms) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.name;
    e << YAML::Key << "type" << YAML::Value << r.type;
    e << YAML::Key << "floor" << YAML::Value;
    EmitPoly(e, r.floor);
    e << YAML::Key << "floor_material" << YAML::Value << ToString(r.floor_material);
    e << YAML::Key << "floor_color" << YAML::Value;
    EmitVec(e, r.floor_color.data(), 3);
    e << YAML::Key << "ceiling_color" << YAML::Value;
    EmitVec(e, r.ceiling_color.data(), 3);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "walls" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : d.walls) {
    e << YAML::BeginMap;
    if (w.is_arc) {
      e << YAML::Key << "arc" << YAML::Value << YAML::Flow << YAML::BeginMap;
      e << YAML::Key << "center" << YAML::Value;
      EmitVec(e, w.arc_center.data(), 2);
      e << YAML::Key << "radius_m" << YAML::Value << w.arc_radius_m;
      e << YAML::Key << "start_deg" << YAML::Value << w.arc_start_deg;
      e << YAML::Key << "end_deg" << YAML::Value << w.arc_end_deg;
      e << YAML::Key << "segments" << YAML::Value << w.arc_segments;
      e << YAML::EndMap;
    } else {
      e << YAML::Key << "from" << YAML::Value;
      EmitVec(e, w.from.data(), 2);
      e << YAML::Key << "to" << YAML::Value;
      EmitVec(e, w.to.data(), 2);
    }
    if (w.height_m > 0) e << YAML::Key << "height_m" << YAML::Value << w.height_m;
    e << YAML::Key << "material" << YAML::Value << ToString(w.material);
    e << YAML::Key << "color" << YAML::Value;
    EmitVec(e, w.color.data(), 3);
    if (!w.openings.empty()) {
      e << YAML::Key << "openings" << YAML::Value << YAML::BeginSeq;
      for (const auto& o : w.openings) {
        e << YAML::Flow << YAML::BeginMap << YAML::Key << "type" << YAML::Value << o.type;
        e << YAML::Key << "offset_m" << YAML::Value << o.offset_m;
        e << YAML::Key << "width_m" << YAML::Value << o.width_m;
        e << YAML::Key << "bottom_m" << YAML::Value << o.bottom_m;
        e << YAML::Key << "top_m" << YAML::Value << o.top_m << YAML::EndMap;
      }
      e << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "boxes" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : d.boxes) {
    e << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "class" << YAML::Value << ToString(b.cls);
    e << YAML::Key << "center" << YAML::Value;
    EmitVec(e, b.center.data(), 3);
    e << YAML::Key << "size" << YAML::Value;
    EmitVec(e, b.size.data(), 3);
    e << YAML::Key << "yaw_deg" << YAML::Value << b.yaw_deg;
    e << YAML::Key << "material" << YAML::Value << ToString(b.material);
    e << YAML::Key << "color" << YAML::Value;
    EmitVec(e, b.color.data(), 3);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (!d.waypoints.empty()) {
    e << YAML::Key << "waypoints" << YAML::Value;
    EmitPoly(e, d.waypoints);
    e << YAML::Key << "waypoints_loop" << YAML::Value << d.waypoints_loop;
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace strux::synth
