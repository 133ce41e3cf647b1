// viewer.html: the page is self-contained, and headless Chromium renders it: the screenshot is
// not blank (walls and floors in their class colours) and the node counts the page reports
// equal the graph's.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/scene_graph_io.hpp"
#include "io/viewer_html.hpp"
#include "tests/io/fixtures.hpp"
#include "tests/scene_graph/fixture.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;
using scene_graph::SceneGraph;
using strux::testing::Slurp;
using strux::testing::TempDir;
using strux::testing::TwoSpacesMap;

size_t Occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::vector<Eigen::Isometry3d> Trajectory() {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i <= 40; ++i) {
    const double x = 0.5 + 7.0 * i / 40.0;
    poses.push_back(Eigen::Isometry3d(Eigen::Translation3d(x, 1.5 + 0.6 * std::sin(x), 1.4)));
  }
  return poses;
}

TEST(ViewerHtml, IsSelfContained) {
  const SceneGraph g = TwoSpacesMap().Build();
  const std::string page = ViewerHtml(g, Trajectory(), "lab </script><b>x</b>");
  EXPECT_EQ(page.find("/*@STRUX_"), std::string::npos);         // every marker filled
  EXPECT_NE(page.find("REVISION=\"111\""), std::string::npos);  // three.js inlined
  EXPECT_NE(page.find("OrbitControls"), std::string::npos);
  EXPECT_NE(page.find("id=\"strux-counts\""), std::string::npos);
  // No external resources, and the title cannot close the data script early.
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(Occurrences(page, "<script>"), Occurrences(page, "</script>"));
  EXPECT_EQ(Occurrences(page, "</script>"), 5u);
  EXPECT_NE(page.find("lab \\u003c/script>\\u003cb>x\\u003c/b>"), std::string::npos);
  // three.js and OrbitControls byte for byte (the build embeds them in chunks).
  for (const char* path : {STRUX_THREE_MIN_JS, STRUX_ORBIT_CONTROLS_JS}) {
    const std::string js = Slurp(path);
    ASSERT_FALSE(js.empty()) << path;
    EXPECT_NE(page.find(js), std::string::npos) << path;
  }
}

TEST(ViewerHtml, WritesAtomically) {
  TempDir tmp("viewer");
  const std::string path = tmp.str() + "/sub/viewer.html";
  WriteViewerHtml(TwoSpacesMap().Build(), Trajectory(), path);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_GT(fs::file_size(path), 800000u);  // three.js is inside
}

/// Chromium's executable, or "" when none is installed.
std::string FindChromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return name;
  }
  return "";
}

/// Runs headless Chromium (software WebGL through ANGLE's SwiftShader) on `url` with `mode`
/// ("--dump-dom" or "--screenshot=FILE"), stdout to `out`. Returns the exit status.
int RunChromium(const std::string& chromium, const TempDir& tmp, const std::string& mode,
                const std::string& url, const std::string& out) {
  const std::string cmd = "timeout 60 " + chromium +
                          " --headless --no-sandbox --disable-gpu --use-angle=swiftshader"
                          " --enable-unsafe-swiftshader --disable-dev-shm-usage --no-first-run"
                          " --hide-scrollbars --window-size=800,600 --virtual-time-budget=5000"
                          " --user-data-dir='" +
                          tmp.str() + "/profile' " + mode + " '" + url + "' >'" + out + "' 2>'" +
                          tmp.str() + "/chromium.log'";
  return std::system(cmd.c_str());
}

/// Text of the element <pre id="ID"> in a DOM dump.
std::string ElementText(const std::string& dom, const std::string& id) {
  const std::string open = "id=\"" + id + "\">";
  const size_t at = dom.find(open);
  if (at == std::string::npos) return "";
  const size_t from = at + open.size();
  return dom.substr(from, dom.find('<', from) - from);
}

TEST(ViewerHtml, RendersInHeadlessChromium) {
  const std::string chromium = FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium; scripts/setup.sh)";
  }
  const auto start = std::chrono::steady_clock::now();
  TempDir tmp("viewer");
  const SceneGraph g = TwoSpacesMap().Build();
  const std::string html = tmp.str() + "/viewer.html";
  WriteViewerHtml(g, Trajectory(), html, "two spaces");
  const std::string url = "file://" + html;

  const std::string dom_path = tmp.str() + "/dom.html";
  ASSERT_EQ(RunChromium(chromium, tmp, "--dump-dom", url, dom_path), 0)
      << Slurp(tmp.str() + "/chromium.log");
  const std::string dom = Slurp(dom_path);
  EXPECT_NE(dom.find(std::string("<title>") + kViewerRenderedTitle + "</title>"), std::string::npos)
      << "page did not render: " << ElementText(dom, "strux-error");
  const std::string counts_text = ElementText(dom, kViewerCountsElementId);
  nlohmann::json counts;
  ASSERT_NO_THROW(counts = nlohmann::json::parse(counts_text)) << counts_text;
  // The page's counts against the JSON's (the file the page was built from).
  const nlohmann::ordered_json j = SceneGraphJson(g);
  EXPECT_EQ(counts["keyframe"], j["keyframes"].size());
  EXPECT_EQ(counts["component"], j["components"].size());
  EXPECT_EQ(counts["room"], j["rooms"].size());
  EXPECT_EQ(counts["door"], j["doors"].size());
  EXPECT_EQ(counts["storey"], j["storeys"].size());
  EXPECT_EQ(counts["edge"], j["edges"].size());

  const std::string png = std::string(STRUX_BINARY_DIR) + "/tests/viewer_screenshot.png";
  fs::remove(png);
  ASSERT_EQ(RunChromium(chromium, tmp, "--screenshot='" + png + "'", url, tmp.str() + "/shot.out"),
            0)
      << Slurp(tmp.str() + "/chromium.log");
  const cv::Mat bgr = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty()) << png;
  EXPECT_EQ(bgr.cols, 800);
  EXPECT_EQ(bgr.rows, 600);
  cv::Scalar mean, stddev;
  cv::meanStdDev(bgr.reshape(1), mean, stddev);
  EXPECT_GT(stddev[0], 8.0) << "screenshot looks blank";
  // Walls and floors are drawn unlit in their class colours: count pixels near each colour.
  const auto near = [&](const scene_graph::Rgb& c) {
    cv::Mat mask;
    cv::inRange(bgr, cv::Scalar(c.b - 6, c.g - 6, c.r - 6), cv::Scalar(c.b + 6, c.g + 6, c.r + 6),
                mask);
    return cv::countNonZero(mask);
  };
  EXPECT_GT(near(scene_graph::ClassColor(semantics::SemanticClass::kWall)), 500);
  EXPECT_GT(near(scene_graph::ClassColor(semantics::SemanticClass::kFloor)), 500);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 30.0);
}

TEST(ViewerHtml, ClickOnANodeShowsItsDetails) {
  const std::string chromium = FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium; scripts/setup.sh)";
  }
  TempDir tmp("viewer");
  std::string page = ViewerHtml(TwoSpacesMap().Build(), Trajectory());
  // A click (press and release without moving) where the node of wall 1 is drawn.
  const std::string click = R"js(<script>
(function () {
  var v = window.STRUX_VIEWER;
  var p = v.nodes['component:1'].position.clone().project(v.camera);
  var r = v.renderer.domElement.getBoundingClientRect();
  var at = {clientX: r.left + (p.x + 1) / 2 * r.width, clientY: r.top + (1 - p.y) / 2 * r.height,
            bubbles: true};
  v.renderer.domElement.dispatchEvent(new PointerEvent('pointerdown', at));
  v.renderer.domElement.dispatchEvent(new PointerEvent('pointerup', at));
})();
</script>
)js";
  page.insert(page.rfind("</body>"), click);
  const std::string html = tmp.str() + "/viewer.html";
  strux::testing::WriteText(html, page);
  const std::string dom_path = tmp.str() + "/dom.html";
  ASSERT_EQ(RunChromium(chromium, tmp, "--dump-dom", "file://" + html, dom_path), 0)
      << Slurp(tmp.str() + "/chromium.log");
  const std::string text = ElementText(Slurp(dom_path), "strux-info-text");
  EXPECT_EQ(text.rfind("component 1\nlabel: wall\nobservations: 12\n", 0), 0u) << text;
}

}  // namespace
}  // namespace strux::io
