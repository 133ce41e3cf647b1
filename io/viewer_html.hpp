#pragma once
/// \file viewer_html.hpp
/// viewer.html: a self-contained three.js page (docs/formats.md, "viewer.html") showing the map
/// (planes coloured by class, room outlines with labels, doors, the trajectory) and the scene
/// graph's layers stacked above it, with orbit controls, layer toggles and click-to-inspect.
/// three.js r111 and OrbitControls (Debian libjs-three) and the page's script are inlined, so
/// the file opens offline from the file system.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "strux/scene_graph/scene_graph.hpp"

namespace strux::io {

/// Element id of the page's node counts: a <pre> holding
/// {"keyframe": N, "component": N, "room": N, "door": N, "storey": N, "edge": N}, the nodes and
/// edges the page drew (filled in by its script; "{}" until then).
inline constexpr const char* kViewerCountsElementId = "strux-counts";

/// document.title of a page that has drawn its first frame (on a script or WebGL error the title
/// becomes "strux viewer: error" and the element "strux-error" holds the message).
inline constexpr const char* kViewerRenderedTitle = "strux viewer: rendered";

/// The page for `graph` and the camera trajectory (camera-to-world poses, drawn as a line
/// through their positions; long trajectories are thinned to at most 20000 points). `title`
/// is shown in the page's legend.
std::string ViewerHtml(const scene_graph::SceneGraph& graph,
                       const std::vector<Eigen::Isometry3d>& trajectory_T_world_camera,
                       const std::string& title = "strux map");

/// Writes ViewerHtml(...) to `path` atomically (`path.partial` + rename). Throws InputError
/// naming the file when it cannot be written.
void WriteViewerHtml(const scene_graph::SceneGraph& graph,
                     const std::vector<Eigen::Isometry3d>& trajectory_T_world_camera,
                     const std::string& path, const std::string& title = "strux map");

}  // namespace strux::io
