#include "synth/sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "io/errors.hpp"
#include "io/png_encode.hpp"
#include "synth/ground_truth_io.hpp"
#include "synth/random.hpp"
#include "synth/scene_io.hpp"

namespace strux::synth {

namespace {

namespace fs = std::filesystem;

/// libpng at zlib level 1 (sequences are large; io/png_encode.hpp says why not cv::imwrite).
void WritePng(const std::string& path, const cv::Mat& m) { io::WritePng(path, m, 1); }

std::string Stamp(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

std::string PoseLine(double t, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", t,
                T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(),
                q.w());
  return buf;
}

class TextFile {
 public:
  explicit TextFile(const std::string& path) : path_(path), f_(path) {
    if (!f_) throw io::InputError(path, "cannot write");
  }
  TextFile& operator<<(const std::string& s) {
    f_ << s;
    if (!f_) throw io::InputError(path_, "write failed");
    return *this;
  }

 private:
  std::string path_;
  std::ofstream f_;
};

/// intrinsics.txt: a comment line and "fx fy cx cy width height" (pixels).
std::string IntrinsicsText(const RenderConfig& r) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f %d %d\n", r.fx, r.fy, r.cx, r.cy, r.width,
                r.height);
  return std::string("# fx fy cx cy width height (pixels)\n") + buf;
}

/// The files of the drifted view DIR/drifted/ (sequence.hpp), in the order written.
const char* const kDriftedFiles[] = {"rgb.txt",         "depth.txt",   "associations.txt",
                                     "groundtruth.txt", "gravity.txt", "intrinsics.txt"};

/// Writes DIR/drifted/: TUM index files naming ../rgb/ and ../depth/, the drifted poses as its
/// groundtruth.txt, and the intrinsics and gravity of DIR. `head` is the files' comment line.
void WriteDriftedView(const std::string& out_dir, const std::string& head, const Trajectory& traj,
                      const DriftedPoses& drifted, const RenderConfig& render) {
  const std::string dir = out_dir + "/drifted";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::InputError(dir, "cannot create folder: " + ec.message());
  TextFile rgb(dir + "/rgb.txt"), depth(dir + "/depth.txt"), assoc(dir + "/associations.txt"),
      gt(dir + "/groundtruth.txt");
  rgb << "# color images (of the sequence folder ..)\n" << head << "# timestamp filename\n";
  depth << "# depth maps (scale 5000 = 1 m, of the sequence folder ..)\n"
        << head << "# timestamp filename\n";
  gt << "# drifted poses (camera to world) for the pipeline; exact ones: ../groundtruth.txt\n"
     << head << "# timestamp tx ty tz qx qy qz qw\n";
  for (size_t i = 0; i < traj.timestamps_s.size(); ++i) {
    const std::string t = Stamp(traj.timestamps_s[i]), name = t + ".png";
    rgb << t + " ../rgb/" + name + "\n";
    depth << t + " ../depth/" + name + "\n";
    assoc << t + " ../rgb/" + name + " " + t + " ../depth/" + name + "\n";
    gt << PoseLine(traj.timestamps_s[i], drifted.T_world_camera[i]);
  }
  TextFile(dir + "/gravity.txt") << "0 0 -1\n";
  TextFile(dir + "/intrinsics.txt") << IntrinsicsText(render);
}

/// Removes a DIR/drifted/ view left by an earlier run with pose drift (only the files
/// WriteDriftedView writes, then the folder if it is empty), so that no stale poses remain.
void RemoveDriftedView(const std::string& out_dir) {
  const fs::path dir = fs::path(out_dir) / "drifted";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const char* f : kDriftedFiles) fs::remove(dir / f, ec);
  if (fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

}  // namespace

SynthSummary WriteSynthSequence(const SceneDescription& desc, const SynthConfig& config,
                                const std::string& out_dir, const SynthProgress& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  config.Validate();
  const SceneModel scene = BuildScene(desc);
  const Trajectory traj = GenerateTrajectory(scene, config.trajectory, config.seed);
  const auto odo = SimulateOdometry(traj.T_world_camera, config.odometry, config.seed);
  DriftedPoses drifted;
  if (config.pose_drift.Enabled()) {
    drifted = ApplyPoseDrift(traj.T_world_camera, config.pose_drift, config.seed);
  }
  Renderer renderer(scene, config.render);
  const SegNoiseParams seg = SegNoiseParamsFor(config.seg_noise);

  std::error_code ec;
  std::vector<std::string> subdirs{"rgb", "depth", "label", "instance"};
  if (config.write_seg) {
    subdirs.push_back("label_pred");
    subdirs.push_back("confidence");
  }
  for (const auto& d : subdirs) {
    fs::create_directories(fs::path(out_dir) / d, ec);
    if (ec) throw io::InputError(out_dir + "/" + d, "cannot create folder: " + ec.message());
  }
  WriteGroundTruthScene(scene.ground_truth, out_dir + "/scene.json");
  TextFile(out_dir + "/scene.yaml") << DumpSceneDescription(desc);
  TextFile(out_dir + "/gravity.txt") << "0 0 -1\n";
  TextFile(out_dir + "/intrinsics.txt") << IntrinsicsText(config.render);
  TextFile rgb_txt(out_dir + "/rgb.txt"), depth_txt(out_dir + "/depth.txt"),
      assoc_txt(out_dir + "/associations.txt"), gt_txt(out_dir + "/groundtruth.txt"),
      odo_txt(out_dir + "/odometry.txt");
  const std::string head =
      "# strux synth: " + desc.name + " seed " + std::to_string(config.seed) + "\n";
  rgb_txt << "# color images\n" << head << "# timestamp filename\n";
  depth_txt << "# depth maps (scale 5000 = 1 m)\n" << head << "# timestamp filename\n";
  gt_txt << "# ground truth trajectory (camera to world)\n"
         << head << "# timestamp tx ty tz qx qy qz qw\n";
  odo_txt << "# simulated drifting odometry (camera to world)\n"
          << head << "# timestamp tx ty tz qx qy qz qw\n";

  std::vector<double> render_ms;
  const size_t n = traj.T_world_camera.size();
  const int W = config.render.width, H = config.render.height;
  for (size_t i = 0; i < n; ++i) {
    const double t = traj.timestamps_s[i];
    const uint64_t frame_seed = Hash64(config.seed, i);
    FramePhotometry photo;
    photo.exposure_gain = ExposureGainAt(config.render.color_noise, config.seed, t);
    photo.has_previous = i > 0;
    photo.T_world_previous = traj.T_world_camera[i > 0 ? i - 1 : 0];
    const auto r0 = std::chrono::steady_clock::now();
    RenderedFrame f = renderer.Render(traj.T_world_camera[i], frame_seed, photo);
    render_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - r0).count());
    const std::string name = Stamp(t) + ".png";
    cv::Mat rgb(H, W, CV_8UC3, f.color.data.data()), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    WritePng(out_dir + "/rgb/" + name, bgr);
    WritePng(out_dir + "/depth/" + name, cv::Mat(H, W, CV_16UC1, f.depth.raw.data.data()));
    WritePng(out_dir + "/label/" + name, cv::Mat(H, W, CV_8UC1, f.label.data.data()));
    WritePng(out_dir + "/instance/" + name, cv::Mat(H, W, CV_16UC1, f.instance.data.data()));
    if (config.write_seg) {
      SegPrediction p = SimulateSegmentation(scene.ground_truth, f.color_instance, seg,
                                             Hash64(frame_seed, 0x5E6ull), t);
      WritePng(out_dir + "/label_pred/" + name, cv::Mat(H, W, CV_8UC1, p.label.data.data()));
      WritePng(out_dir + "/confidence/" + name, cv::Mat(H, W, CV_8UC1, p.confidence.data.data()));
    }
    rgb_txt << Stamp(t) + " rgb/" + name + "\n";
    depth_txt << Stamp(t) + " depth/" + name + "\n";
    assoc_txt << Stamp(t) + " rgb/" + name + " " + Stamp(t) + " depth/" + name + "\n";
    gt_txt << PoseLine(t, traj.T_world_camera[i]);
    odo_txt << PoseLine(t, odo[i]);
    if (progress) progress(i + 1, n);
  }
  if (config.pose_drift.Enabled()) {
    WriteDriftedView(out_dir, head, traj, drifted, config.render);
  } else {
    RemoveDriftedView(out_dir);
  }
  SynthSummary s;
  s.dir = out_dir;
  s.frames = n;
  std::vector<double> sorted = render_ms;
  std::sort(sorted.begin(), sorted.end());
  s.median_render_ms = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  s.scene = scene.ground_truth;
  s.trajectory = traj;
  s.drifted = std::move(drifted);
  s.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return s;
}

}  // namespace strux::synth
