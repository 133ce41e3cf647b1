#include "io/viewer_html.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/scene_graph_io.hpp"

// Defined in the source that io/CMakeLists.txt generates from web/ and libjs-three.
namespace strux::io::viewer_assets {
std::string Template();
std::string ViewerJs();
std::string ThreeJs();
std::string OrbitControlsJs();
}  // namespace strux::io::viewer_assets

namespace strux::io {
namespace {

/// JSON text that is safe inside an inline <script>: '<' only occurs inside JSON strings, where
/// the escape \u003c means the same, and without it "</script>" in a title would end the script.
std::string ScriptSafeJson(const nlohmann::ordered_json& j) {
  const std::string text = j.dump(-1, ' ', true);  // ASCII only: no U+2028 line breaks in JS
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Hex(const scene_graph::Rgb& c) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

}  // namespace

std::string ViewerHtml(const scene_graph::SceneGraph& graph,
                       const std::vector<Eigen::Isometry3d>& trajectory, const std::string& title) {
  nlohmann::ordered_json data;
  data["title"] = title;
  data["graph"] = SceneGraphJson(graph);
  // Thin long trajectories: the line looks the same, the page stays small.
  constexpr size_t kMaxPoints = 20000;
  const size_t step = std::max<size_t>(1, (trajectory.size() + kMaxPoints - 1) / kMaxPoints);
  auto traj = nlohmann::ordered_json::array();
  for (size_t i = 0; i < trajectory.size(); i += step) {
    const Eigen::Vector3d p = trajectory[i].translation();
    traj.push_back({p.x(), p.y(), p.z()});
  }
  if (!trajectory.empty() && (trajectory.size() - 1) % step != 0) {
    const Eigen::Vector3d p = trajectory.back().translation();
    traj.push_back({p.x(), p.y(), p.z()});
  }
  data["trajectory"] = std::move(traj);
  data["class_colors"] = {
      {"wall", Hex(scene_graph::ClassColor(semantics::SemanticClass::kWall))},
      {"floor", Hex(scene_graph::ClassColor(semantics::SemanticClass::kFloor))}};
  data["counts_element_id"] = kViewerCountsElementId;
  data["rendered_title"] = kViewerRenderedTitle;

  // Fill the template's markers in their order in the file: three.js first (it is the largest
  // text and must not be scanned for the later markers).
  const std::string tmpl = viewer_assets::Template();
  const std::string markers[] = {"/*@STRUX_THREE_JS@*/", "/*@STRUX_ORBIT_CONTROLS_JS@*/",
                                 "/*@STRUX_DATA@*/", "/*@STRUX_VIEWER_JS@*/"};
  const std::string texts[] = {viewer_assets::ThreeJs(), viewer_assets::OrbitControlsJs(),
                               ScriptSafeJson(data), viewer_assets::ViewerJs()};
  std::string page;
  size_t from = 0;
  for (size_t i = 0; i < 4; ++i) {
    const size_t at = tmpl.find(markers[i], from);
    if (at == std::string::npos) {
      throw std::logic_error("viewer template lacks the marker " + markers[i] + " (in order)");
    }
    page.append(tmpl, from, at - from);
    page += texts[i];
    from = at + markers[i].size();
  }
  page.append(tmpl, from, std::string::npos);
  return page;
}

void WriteViewerHtml(const scene_graph::SceneGraph& graph,
                     const std::vector<Eigen::Isometry3d>& trajectory, const std::string& path,
                     const std::string& title) {
  WriteFileAtomically(path, ViewerHtml(graph, trajectory, title));
}

}  // namespace strux::io
