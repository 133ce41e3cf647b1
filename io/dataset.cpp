/// Dataset readers: TUM RGB-D / ICL-NUIM (TUM layout), ScanNet exported frames, 7-Scenes.
/// Index files are parsed in OpenDataset; images and per-frame pose files only in Read(i).
#include "io/dataset.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <utility>
#include <vector>

#include "io/image_io.hpp"
#include "io/seven_scenes_poses.hpp"
#include "io/trajectory.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool ParseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

/// All whitespace-separated numbers of a small text (intrinsics, poses, gravity); `path` names
/// it in errors. `error_is_frame` selects BadFrameError (per-frame files) or BadDatasetError.
std::vector<double> ParseNumbers(std::istream& in, const std::string& path, bool error_is_frame) {
  auto fail = [&](const std::string& problem) -> std::vector<double> {
    if (error_is_frame) throw BadFrameError(path, problem);
    throw BadDatasetError(path, problem);
  };
  std::vector<double> v;
  std::string tok;
  // No small matrix file holds more than a few dozen numbers; stop early on a huge file.
  while (in >> tok) {
    double x = 0.0;
    if (!ParseDouble(tok, x)) {
      return fail("not a number: '" + (tok.size() > 40 ? tok.substr(0, 40) + "..." : tok) + "'");
    }
    if (v.size() == 64) return fail("expected a small matrix, found more than 64 numbers");
    v.push_back(x);
  }
  return v;
}

/// ParseNumbers on the regular file at `path` (FIFOs and folders refused without opening).
std::vector<double> ReadNumbers(const std::string& path, bool error_is_frame) {
  if (auto problem = NotARegularFile(path)) {
    if (error_is_frame) throw BadFrameError(path, *problem);
    throw BadDatasetError(path, *problem);
  }
  std::ifstream in(path);
  if (!in) {
    if (error_is_frame) throw BadFrameError(path, "cannot open file");
    throw BadDatasetError(path, "cannot open file");
  }
  return ParseNumbers(in, path, error_is_frame);
}

}  // namespace

// Declared in io/seven_scenes_poses.hpp (shared with ReadSevenScenesPoses).
Eigen::Isometry3d ReadPoseMatrix(const std::string& path) {
  RequireRegularFile<BadFrameError>(path);
  std::ifstream in(path);
  if (!in) throw BadFrameError(path, "cannot open file");
  return ParsePoseMatrix(in, path);
}

Eigen::Isometry3d ParsePoseMatrix(std::istream& in, const std::string& path) {
  const std::vector<double> v = ParseNumbers(in, path, true);
  if (v.size() != 16) {
    throw BadFrameError(path,
                        "pose must be 16 numbers (4x4 matrix), got " + std::to_string(v.size()));
  }
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[r * 4 + c];
  // ScanNet marks frames without tracking with -inf; such a frame is unusable for mapping.
  if (!M.allFinite()) throw BadFrameError(path, "pose has non-finite values");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double ortho_err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho_err > 1e-3 || R.determinant() < 0.0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
    throw BadFrameError(path,
                        "pose is not a rigid transform (rotation not orthonormal or last "
                        "row not 0 0 0 1)");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Re-orthonormalize: the files hold 7-8 significant digits.
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

namespace {

/// Unit gravity from a file of three numbers. Throws BadDatasetError when it is not a vector.
Eigen::Vector3d ReadGravity(const std::string& path) {
  const std::vector<double> v = ReadNumbers(path, false);
  if (v.size() != 3) {
    throw BadDatasetError(path, "gravity must be 3 numbers, got " + std::to_string(v.size()));
  }
  const Eigen::Vector3d g(v[0], v[1], v[2]);
  if (!g.allFinite() || g.norm() < 1e-9) throw BadDatasetError(path, "gravity is not a direction");
  return g.normalized();
}

/// One frame in the index: file paths and, for TUM, the pose interpolated at open.
struct FrameEntry {
  double timestamp = 0.0;
  std::string color_path;  ///< Empty when the dataset has no colour for this frame.
  std::string depth_path;
  std::string pose_path;  ///< Per-frame pose file read in Read(); empty for none.
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< Pose known at open (TUM).
  std::string pose_problem;       ///< Non-empty: the frame's pose is bad (BadFrameError on Read).
  std::string pose_problem_file;  ///< The file holding the bad pose.
};

/// How a reader treats colour that does not match the depth resolution.
enum class ColorSize { kMustMatch, kResizeToDepth };

/// The common reader: a frame index, one camera, one depth scale.
class IndexedDataset final : public Dataset {
 public:
  IndexedDataset(std::string kind, std::string dir, std::vector<FrameEntry> frames,
                 PinholeCamera camera, double depth_scale, ColorSize color_size,
                 std::optional<Eigen::Vector3d> gravity, const DatasetOptions& options)
      : kind_(std::move(kind)),
        dir_(std::move(dir)),
        frames_(std::move(frames)),
        camera_(camera),
        depth_scale_(depth_scale),
        color_size_(color_size),
        gravity_(std::move(gravity)),
        options_(options) {}

  size_t size() const override { return frames_.size(); }
  PinholeCamera Camera() const override { return camera_; }
  std::optional<Eigen::Vector3d> GravityWorld() const override { return gravity_; }
  std::string Describe() const override {
    return kind_ + ":" + dir_ + " (" + std::to_string(frames_.size()) + " frames, " +
           std::to_string(camera_.width) + "x" + std::to_string(camera_.height) + ")";
  }

  RgbdFrame Read(size_t index) const override {
    if (index >= frames_.size()) {
      throw BadFrameError(dir_, "frame index " + std::to_string(index) + " out of range (" +
                                    std::to_string(frames_.size()) + " frames)");
    }
    const FrameEntry& e = frames_[index];
    RgbdFrame f;
    f.index = index;
    f.timestamp = e.timestamp;
    f.camera = camera_;
    f.depth_name = fs::path(e.depth_path).filename().string();
    f.color_name = e.color_path.empty() ? "" : fs::path(e.color_path).filename().string();

    // The header is checked against the dataset's resolution before any pixel is decoded.
    ImageLimits limits;
    limits.max_pixels = options_.max_image_pixels;
    limits.expected_width = camera_.width;
    limits.expected_height = camera_.height;
    f.depth = ReadDepthImage(e.depth_path, depth_scale_, limits);
    if (options_.check_depth) CheckDepthPlausible(f.depth, e.depth_path);

    if (!e.pose_problem.empty()) {
      throw BadFrameError(e.pose_problem_file, e.pose_problem + " (frame " + f.depth_name + ")");
    }
    if (e.T_world_camera) f.T_world_camera = e.T_world_camera;
    if (!e.pose_path.empty()) f.T_world_camera = ReadPoseMatrix(e.pose_path);

    if (options_.load_color && !e.color_path.empty()) {
      ImageLimits color_limits;
      color_limits.max_pixels = options_.max_image_pixels;
      if (color_size_ == ColorSize::kResizeToDepth) {
        f.color = ReadColorImage(e.color_path, camera_.width, camera_.height, color_limits);
      } else {
        f.color = ReadColorImage(e.color_path, 0, 0, color_limits);
        if (f.color.width != f.depth.width() || f.color.height != f.depth.height()) {
          throw BadFrameError(e.color_path, "colour image is " + std::to_string(f.color.width) +
                                                "x" + std::to_string(f.color.height) +
                                                " but depth image " + f.depth_name + " is " +
                                                std::to_string(f.depth.width()) + "x" +
                                                std::to_string(f.depth.height()));
        }
      }
    }
    return f;
  }

 private:
  std::string kind_;
  std::string dir_;
  std::vector<FrameEntry> frames_;
  PinholeCamera camera_;
  double depth_scale_;
  ColorSize color_size_;
  std::optional<Eigen::Vector3d> gravity_;
  DatasetOptions options_;
};

/// True when `path` names a directory entry of any type (also a dangling or looping symlink):
/// such an index file is then read and its problem reported, never silently skipped.
bool Present(const fs::path& path) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(path, ec));
}

/// Gives an open-time warning to options.warn, or to stderr when none is set.
void Warn(const DatasetOptions& options, const std::string& line) {
  if (options.warn) {
    options.warn(line);
  } else {
    std::cerr << "strux: warning: " << line << "\n";
  }
}

/// Checks that `dir` is a readable folder; throws BadDatasetError otherwise.
void CheckFolder(const std::string& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (ec && ec.value() == ELOOP)
    throw BadDatasetError(dir, "symlink loop (too many levels of symbolic links)");
  if (ec && ec.value() == EACCES) throw BadDatasetError(dir, "permission denied");
  if (!fs::exists(st)) throw BadDatasetError(dir, "no such folder");
  if (!fs::is_directory(st)) throw BadDatasetError(dir, "not a folder");
  fs::directory_iterator it(dir, ec);
  if (ec) throw BadDatasetError(dir, "cannot read folder: " + ec.message());
}

/// File names in `dir` (not recursive). Throws BadDatasetError when the folder cannot be listed.
std::vector<std::string> ListFiles(const std::string& dir) {
  std::error_code ec;
  std::vector<std::string> names;
  fs::directory_iterator it(dir, ec);
  if (ec) throw BadDatasetError(dir, "cannot read folder: " + ec.message());
  for (const auto& entry : it) {
    if (entry.is_regular_file(ec) || entry.is_symlink(ec)) {
      names.push_back(entry.path().filename().string());
    }
  }
  return names;
}

/// Picks the nominal depth resolution from the headers of up to 9 frames spread over the
/// sequence (decodes nothing): the most frequent size wins (ties: the earlier frame), so one odd
/// frame, even frame 0, is rejected at Read time rather than every good frame. Frames whose
/// header is unreadable or over the size limit do not vote.
void SetResolutionFromFrames(PinholeCamera& camera, const std::vector<FrameEntry>& frames,
                             int64_t max_pixels) {
  const size_t n = frames.size();
  const size_t samples = std::min<size_t>(n, 9);
  std::vector<std::pair<std::pair<int, int>, int>> votes;  // size, count (in first-seen order)
  for (size_t k = 0; k < samples; ++k) {
    const size_t i = samples == 1 ? 0 : k * (n - 1) / (samples - 1);
    const auto wh = ReadImageHeaderSize(frames[i].depth_path);
    if (!wh || int64_t{wh->first} * wh->second > max_pixels) continue;
    auto it =
        std::find_if(votes.begin(), votes.end(), [&](const auto& v) { return v.first == *wh; });
    if (it == votes.end()) {
      votes.push_back({*wh, 1});
    } else {
      ++it->second;
    }
  }
  if (votes.empty()) return;  // Keep the nominal size of the intrinsics.
  const auto best = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
    return a.second < b.second;  // max_element keeps the first of equal counts.
  });
  camera.width = best->first.first;
  camera.height = best->first.second;
}

/// Throws BadDatasetError naming `source` for intrinsics no camera has: a focal length below
/// 1 pixel or negative (`allow_negative_fy` for ICL-NUIM's flipped y axis), or a principal point
/// outside the image.
void CheckIntrinsicsValues(const PinholeCamera& c, const std::string& source,
                           bool allow_negative_fy) {
  auto num = [](double v) {
    std::ostringstream ss;
    ss << v;
    return ss.str();
  };
  if (!(c.fx >= 1.0) || !std::isfinite(c.fx))
    throw BadDatasetError(source,
                          "fx must be a focal length of at least 1 pixel, got " + num(c.fx));
  const double fy = allow_negative_fy ? std::abs(c.fy) : c.fy;
  if (!(fy >= 1.0) || !std::isfinite(fy))
    throw BadDatasetError(source,
                          "fy must be a focal length of at least 1 pixel, got " + num(c.fy));
  if (!(c.cx >= 0.0 && c.cx <= c.width) || !(c.cy >= 0.0 && c.cy <= c.height)) {
    throw BadDatasetError(source, "principal point (" + num(c.cx) + ", " + num(c.cy) +
                                      ") is outside the " + std::to_string(c.width) + "x" +
                                      std::to_string(c.height) + " image");
  }
}

void ApplyIntrinsicsOverride(PinholeCamera& camera, const DatasetOptions& options) {
  if (!options.intrinsics) return;
  const Eigen::Vector4d& k = *options.intrinsics;
  camera.fx = k[0];
  camera.fy = k[1];
  camera.cx = k[2];
  camera.cy = k[3];
}

double DepthScale(double dataset_default, const DatasetOptions& options) {
  const double s = options.depth_scale.value_or(dataset_default);
  if (!(s > 0.0) || !std::isfinite(s)) {
    throw BadDatasetError("--depth-scale",
                          "depth scale must be positive, got " + std::to_string(s));
  }
  return s;
}

/// Where a dataset's intrinsics come from, for the checks of Finish.
struct IntrinsicsSource {
  std::string file;                ///< The intrinsics file read, or "" for the dataset's defaults.
  bool has_size = false;           ///< The file gave the image size (strux synth's intrinsics.txt).
  bool allow_negative_fy = false;  ///< ICL-NUIM's defaults have fy < 0.
};

std::unique_ptr<Dataset> Finish(std::string kind, const std::string& dir,
                                std::vector<FrameEntry> frames, PinholeCamera camera,
                                double default_scale, ColorSize color_size,
                                std::optional<Eigen::Vector3d> gravity,
                                const DatasetOptions& options,
                                const IntrinsicsSource& source = {}) {
  if (frames.empty()) throw BadDatasetError(dir, "no frames found");
  if (!(options.max_image_pixels > 0)) {
    throw BadDatasetError(
        dir, "max_image_pixels must be > 0, got " + std::to_string(options.max_image_pixels));
  }
  ApplyIntrinsicsOverride(camera, options);
  if (!source.has_size) SetResolutionFromFrames(camera, frames, options.max_image_pixels);
  try {
    camera.Validate();
  } catch (const std::invalid_argument& e) {
    throw BadDatasetError(dir, e.what());
  }
  // Values a user gave (a file, --intrinsics) must be ones a camera can have.
  if (options.intrinsics) {
    CheckIntrinsicsValues(camera, "--intrinsics", false);
  } else if (!source.file.empty()) {
    CheckIntrinsicsValues(camera, source.file, source.allow_negative_fy);
  }
  return std::make_unique<IndexedDataset>(std::move(kind), dir, std::move(frames), camera,
                                          DepthScale(default_scale, options), color_size,
                                          std::move(gravity), options);
}

// ---------------------------------------------------------------------------------------------
// TUM RGB-D and ICL-NUIM (TUM-compatible layout).

struct StampedFile {
  double timestamp;
  std::string path;  ///< Relative to the dataset folder, as written in the list.
  int line = 0;      ///< 1-based line in the list, for messages.
};

/// Throws BadDatasetError naming `path` and the line unless `cur` comes strictly after `prev`:
/// a repeated or decreasing timestamp in an index file is a broken file, not something to sort.
void CheckAfter(const StampedFile& prev, const StampedFile& cur, const std::string& path) {
  if (cur.timestamp > prev.timestamp) return;
  std::ostringstream ss;
  ss.precision(17);
  ss << "line " << cur.line << ": timestamp " << cur.timestamp
     << (cur.timestamp == prev.timestamp ? " repeats" : " is before") << " line " << prev.line
     << "'s " << prev.timestamp << " (timestamps must increase)";
  throw BadDatasetError(path, ss.str());
}

/// Non-comment lines of a TUM list file split into tokens; BadDatasetError for an unreadable
/// file. `lines` keeps the 1-based line numbers for messages.
std::vector<std::pair<int, std::vector<std::string>>> ReadListLines(const std::string& path) {
  RequireRegularFile<BadDatasetError>(path);
  std::ifstream in(path);
  if (!in) throw BadDatasetError(path, "cannot open index file");
  std::vector<std::pair<int, std::vector<std::string>>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::vector<std::string> toks;
    std::string t;
    while (ss >> t) toks.push_back(t);
    out.emplace_back(n, std::move(toks));
  }
  return out;
}

/// rgb.txt / depth.txt: "timestamp filename" per line.
std::vector<StampedFile> ReadStampedList(const std::string& path) {
  std::vector<StampedFile> files;
  for (const auto& [line, toks] : ReadListLines(path)) {
    double t = 0.0;
    if (toks.size() != 2 || !ParseDouble(toks[0], t) || !std::isfinite(t)) {
      throw BadDatasetError(path,
                            "line " + std::to_string(line) + ": expected 'timestamp filename'");
    }
    files.push_back({t, toks[1], line});
    if (files.size() > 1) CheckAfter(files[files.size() - 2], files.back(), path);
  }
  return files;
}

/// One-to-one nearest-timestamp matching within `max_dt`: all candidate pairs sorted by time
/// difference, taken greedily (as TUM's associate.py). Returns (depth, rgb) index pairs sorted by
/// depth time.
std::vector<std::pair<size_t, size_t>> Associate(const std::vector<StampedFile>& depth,
                                                 const std::vector<StampedFile>& rgb,
                                                 double max_dt) {
  struct Candidate {
    double dt;
    size_t d, c;
  };
  std::vector<Candidate> cands;
  for (size_t i = 0; i < depth.size(); ++i) {
    const double t = depth[i].timestamp;
    auto lo = std::lower_bound(rgb.begin(), rgb.end(), t - max_dt,
                               [](const StampedFile& f, double x) { return f.timestamp < x; });
    for (auto it = lo; it != rgb.end() && it->timestamp <= t + max_dt; ++it) {
      cands.push_back({std::abs(it->timestamp - t), i, static_cast<size_t>(it - rgb.begin())});
    }
  }
  std::stable_sort(cands.begin(), cands.end(),
                   [](const Candidate& a, const Candidate& b) { return a.dt < b.dt; });
  std::vector<char> used_d(depth.size(), 0), used_c(rgb.size(), 0);
  std::vector<std::pair<size_t, size_t>> pairs;
  for (const auto& c : cands) {
    if (used_d[c.d] || used_c[c.c]) continue;
    used_d[c.d] = used_c[c.c] = 1;
    pairs.emplace_back(c.d, c.c);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

/// associations.txt: "t_rgb rgb_file t_depth depth_file" (TUM's associate.py), or depth first
/// (ICL-NUIM's files), told apart by "depth" in the file names.
std::vector<std::pair<StampedFile, StampedFile>> ReadAssociations(const std::string& path) {
  std::vector<std::pair<StampedFile, StampedFile>> out;  // (depth, rgb)
  for (const auto& [line, toks] : ReadListLines(path)) {
    double t1 = 0.0, t2 = 0.0;
    if (toks.size() != 4 || !ParseDouble(toks[0], t1) || !ParseDouble(toks[2], t2) ||
        !std::isfinite(t1) || !std::isfinite(t2)) {
      throw BadDatasetError(path, "line " + std::to_string(line) +
                                      ": expected 'timestamp rgb_file timestamp depth_file'");
    }
    StampedFile a{t1, toks[1], line}, b{t2, toks[3], line};
    const bool depth_first = Lower(toks[1]).find("depth") != std::string::npos &&
                             Lower(toks[3]).find("depth") == std::string::npos;
    if (depth_first) {
      out.emplace_back(a, b);
    } else {
      out.emplace_back(b, a);
    }
  }
  for (size_t i = 1; i < out.size(); ++i) CheckAfter(out[i - 1].first, out[i].first, path);
  return out;
}

/// The last component of `dir` (a trailing slash ignored), lower case.
std::string FolderName(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return Lower(p.filename().string());
}

/// TUM intrinsics by Freiburg camera, from the folder name.
PinholeCamera TumCamera(const std::string& dir) {
  const std::string name = FolderName(dir);
  auto has = [&](const char* a, const char* b) {
    return name.find(a) != std::string::npos || name.find(b) != std::string::npos;
  };
  if (has("freiburg1", "fr1")) return {517.3, 516.5, 318.6, 255.3, 640, 480};
  if (has("freiburg2", "fr2")) return {520.9, 521.0, 325.1, 249.7, 640, 480};
  if (has("freiburg3", "fr3")) return {535.4, 539.2, 320.1, 247.6, 640, 480};
  return {525.0, 525.0, 319.5, 239.5, 640, 480};
}

/// True for a TUM RGB-D benchmark sequence folder as published: rgbd_dataset_freiburg1_*,
/// rgbd_dataset_freiburg2_* or rgbd_dataset_freiburg3_* (any case).
bool IsFreiburgSequence(const std::string& dir) {
  static const std::string kPrefix = "rgbd_dataset_freiburg";
  const std::string name = FolderName(dir);
  return name.size() > kPrefix.size() && name.compare(0, kPrefix.size(), kPrefix) == 0 &&
         name[kPrefix.size()] >= '1' && name[kPrefix.size()] <= '3';
}

/// The camera of a strux synth `intrinsics.txt` ("fx fy cx cy width height" in pixels, '#'
/// comment lines; width and height optional). Throws BadDatasetError naming the file.
PinholeCamera ReadIntrinsicsTxt(const std::string& path, bool* has_size) {
  RequireRegularFile<BadDatasetError>(path);
  std::ifstream in(path);
  if (!in) throw BadDatasetError(path, "cannot open file");
  std::vector<double> v;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::string tok;
    while (ss >> tok) {
      double x = 0.0;
      if (!ParseDouble(tok, x) || !std::isfinite(x))
        throw BadDatasetError(path, "not a number: '" + tok + "'");
      v.push_back(x);
    }
  }
  if (v.size() != 4 && v.size() != 6) {
    throw BadDatasetError(path, "expected fx fy cx cy [width height] (4 or 6 numbers), got " +
                                    std::to_string(v.size()));
  }
  PinholeCamera cam{v[0], v[1], v[2], v[3], 640, 480};
  *has_size = v.size() == 6;
  if (v.size() == 6) {
    // 65535 bounds the cast (no int overflow) and any real sensor.
    if (v[4] < 1 || v[5] < 1 || v[4] > 65535 || v[5] > 65535 || v[4] != std::floor(v[4]) ||
        v[5] != std::floor(v[5])) {
      std::ostringstream ss;
      ss.precision(12);
      ss << "width and height must be integers in 1..65535, got " << v[4] << " " << v[5];
      throw BadDatasetError(path, ss.str());
    }
    cam.width = static_cast<int>(v[4]);
    cam.height = static_cast<int>(v[5]);
  }
  try {
    cam.Validate();
  } catch (const std::invalid_argument& e) {
    throw BadDatasetError(path, e.what());
  }
  return cam;
}

/// A trajectory file of the folder: groundtruth.txt, else a single ICL-NUIM *.gt.freiburg.
std::optional<std::string> FindTrajectory(const std::string& dir, const DatasetOptions& options) {
  const fs::path gt = fs::path(dir) / "groundtruth.txt";
  std::error_code ec;
  if (Present(gt)) {
    // A groundtruth.txt that cannot hold poses leaves the frames unposed, with a warning: the
    // depth frames are still good for plane detection.
    const auto problem = NotARegularFile(gt.string());
    if (!problem && fs::file_size(gt, ec) > 0) return gt.string();
    Warn(options, gt.string() + ": " + (problem ? *problem : std::string("file is empty")) +
                      "; the frames have no ground-truth poses");
    return std::nullopt;
  }
  std::vector<std::string> freiburg;
  for (const auto& name : ListFiles(dir)) {
    if (name.size() > 12 && name.compare(name.size() - 12, 12, ".gt.freiburg") == 0) {
      freiburg.push_back(name);
    }
  }
  if (freiburg.size() == 1) return (fs::path(dir) / freiburg[0]).string();
  return std::nullopt;
}

/// Gives `frames` their poses from the folder's trajectory (FindTrajectory), if any. Returns
/// true when some frame got a pose from groundtruth.txt (TUM's motion-capture ground truth).
bool ApplyTrajectory(const std::string& dir, std::vector<FrameEntry>& frames,
                     const DatasetOptions& options) {
  const auto gt_path = FindTrajectory(dir, options);
  if (!gt_path) return false;
  const Trajectory traj = ReadTumTrajectory(*gt_path);
  const bool mocap = fs::path(*gt_path).filename() == "groundtruth.txt";
  bool posed = false;
  for (auto& e : frames) {
    InterpolatedPose p = InterpolatePose(traj, e.timestamp);
    e.T_world_camera = p.T_world_camera;
    e.pose_problem = p.problem;
    e.pose_problem_file = traj.path;
    posed = posed || (mocap && e.T_world_camera.has_value());
  }
  return posed;
}

/// Gravity in the motion-capture frame of the TUM RGB-D benchmark's groundtruth.txt (Freiburg 1,
/// 2 and 3 sequences). The benchmark's file-format page gives the pose of the colour camera
/// "with respect to the world origin as defined by the motion capture system"
/// (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats) and does not name the axes.
/// The published trajectories show a z-up frame in all three setups: the first poses of
/// fr1/xyz, fr2/xyz and fr3/long_office_household have the camera's x axis within 1.4-4 deg of
/// the x-y plane, the optical axis 28-30 deg below it (looking down at the desk) and the camera
/// 1.4-1.7 m above z = 0; other projects convert this ground truth as z-up. An assumption from
/// the data rather than a documented fact: a gravity.txt beats it and
/// DatasetOptions::tum_mocap_gravity turns it off.
Eigen::Vector3d TumMocapGravity() { return Eigen::Vector3d(0.0, 0.0, -1.0); }

std::unique_ptr<Dataset> OpenTumLayout(const std::string& kind, const std::string& dir,
                                       const DatasetOptions& options) {
  CheckFolder(dir);
  const fs::path root(dir);
  auto abs = [&](const std::string& rel) { return (root / rel).string(); };

  std::vector<FrameEntry> frames;
  const fs::path assoc = root / "associations.txt";
  const fs::path rgb_txt = root / "rgb.txt";
  const fs::path depth_txt = root / "depth.txt";
  std::error_code ec;
  if (Present(assoc)) {
    for (const auto& [d, c] : ReadAssociations(assoc.string())) {
      FrameEntry e;
      e.timestamp = d.timestamp;
      e.depth_path = abs(d.path);
      e.color_path = abs(c.path);
      frames.push_back(std::move(e));
    }
  } else if (Present(depth_txt)) {
    const auto depth = ReadStampedList(depth_txt.string());
    if (Present(rgb_txt)) {
      const auto rgb = ReadStampedList(rgb_txt.string());
      for (const auto& [d, c] : Associate(depth, rgb, options.max_time_diff_s)) {
        FrameEntry e;
        e.timestamp = depth[d].timestamp;
        e.depth_path = abs(depth[d].path);
        e.color_path = abs(rgb[c].path);
        frames.push_back(std::move(e));
      }
      if (frames.empty() && !depth.empty() && !rgb.empty()) {
        throw BadDatasetError(rgb_txt.string(),
                              "no colour image within " + std::to_string(options.max_time_diff_s) +
                                  " s of any depth image in " + depth_txt.string());
      }
    } else {
      // Depth-only sequence: fine for plane detection.
      for (const auto& d : depth) {
        FrameEntry e;
        e.timestamp = d.timestamp;
        e.depth_path = abs(d.path);
        frames.push_back(std::move(e));
      }
    }
  } else {
    throw BadDatasetError(dir, "neither associations.txt nor depth.txt (+ rgb.txt) found");
  }

  const bool posed_by_groundtruth = ApplyTrajectory(dir, frames, options);
  std::optional<Eigen::Vector3d> gravity;
  if (Present(root / "gravity.txt")) {
    gravity = ReadGravity((root / "gravity.txt").string());
  } else if (kind == "tum" && options.tum_mocap_gravity && posed_by_groundtruth &&
             IsFreiburgSequence(dir)) {
    gravity = TumMocapGravity();
  }

  // intrinsics.txt (written by strux synth) beats the folder-name guess; --intrinsics beats
  // both (applied in Finish).
  const fs::path kpath = root / "intrinsics.txt";
  IntrinsicsSource source;
  PinholeCamera cam =
      kind == "icl" ? PinholeCamera{481.2, -480.0, 319.5, 239.5, 640, 480} : TumCamera(dir);
  if (Present(kpath)) {
    cam = ReadIntrinsicsTxt(kpath.string(), &source.has_size);
    source.file = kpath.string();
  }
  return Finish(kind, dir, std::move(frames), cam, 5000.0, ColorSize::kMustMatch, gravity, options,
                source);
}

// ---------------------------------------------------------------------------------------------
// ScanNet exported frames: color/N.jpg, depth/N.png, pose/N.txt, intrinsic/intrinsic_depth.txt.

bool AllDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

std::unique_ptr<Dataset> OpenScanNet(const std::string& dir, const DatasetOptions& options) {
  CheckFolder(dir);
  const fs::path root(dir);
  if (!fs::is_directory(root / "depth")) throw BadDatasetError(dir, "no depth/ folder");
  std::vector<std::pair<long, std::string>> ids;
  for (const auto& name : ListFiles((root / "depth").string())) {
    const fs::path p(name);
    if (p.extension() == ".png" && AllDigits(p.stem().string())) {
      ids.emplace_back(std::strtol(p.stem().string().c_str(), nullptr, 10), p.stem().string());
    }
  }
  std::sort(ids.begin(), ids.end());
  const bool has_color = fs::is_directory(root / "color");
  const bool has_pose = fs::is_directory(root / "pose");
  std::vector<FrameEntry> frames;
  for (const auto& [n, stem] : ids) {
    FrameEntry e;
    e.timestamp = n / 30.0;  // ScanNet exports carry no timestamps; the sensor runs at 30 Hz.
    e.depth_path = (root / "depth" / (stem + ".png")).string();
    if (has_color) {
      fs::path c = root / "color" / (stem + ".jpg");
      if (!fs::exists(c) && fs::exists(root / "color" / (stem + ".png"))) {
        c = root / "color" / (stem + ".png");
      }
      e.color_path = c.string();
    }
    if (has_pose) e.pose_path = (root / "pose" / (stem + ".txt")).string();
    frames.push_back(std::move(e));
  }
  PinholeCamera cam;
  if (!options.intrinsics) {
    const std::string kpath = (root / "intrinsic" / "intrinsic_depth.txt").string();
    const std::vector<double> k = ReadNumbers(kpath, false);
    if (k.size() != 16 && k.size() != 9) {
      throw BadDatasetError(kpath, "intrinsics must be a 4x4 or 3x3 matrix, got " +
                                       std::to_string(k.size()) + " numbers");
    }
    const size_t row = k.size() == 16 ? 4 : 3;
    cam.fx = k[0];
    cam.cx = k[2];
    cam.fy = k[row + 1];
    cam.cy = k[row + 2];
  }
  IntrinsicsSource source;
  if (!options.intrinsics) source.file = (root / "intrinsic" / "intrinsic_depth.txt").string();
  // ScanNet's world frame is z-up.
  return Finish("scannet", dir, std::move(frames), cam, 1000.0, ColorSize::kResizeToDepth,
                Eigen::Vector3d(0, 0, -1), options, source);
}

// ---------------------------------------------------------------------------------------------
// 7-Scenes: frame-NNNNNN.color.png (or .color.jpg), .depth.png, .pose.txt,
// camera-intrinsics.txt.

std::unique_ptr<Dataset> OpenSevenScenes(const std::string& dir, const DatasetOptions& options) {
  CheckFolder(dir);
  const fs::path root(dir);
  std::vector<std::pair<long, std::string>> ids;
  static const std::string kSuffix = ".depth.png";
  for (const auto& name : ListFiles(dir)) {
    if (name.rfind("frame-", 0) != 0 || name.size() <= 6 + kSuffix.size() ||
        name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
      continue;
    }
    const std::string num = name.substr(6, name.size() - 6 - kSuffix.size());
    if (AllDigits(num)) ids.emplace_back(std::strtol(num.c_str(), nullptr, 10), num);
  }
  std::sort(ids.begin(), ids.end());
  std::vector<FrameEntry> frames;
  for (const auto& [n, num] : ids) {
    const std::string base = (root / ("frame-" + num)).string();
    FrameEntry e;
    e.timestamp = n / 30.0;  // 7-Scenes has no timestamps; Kinect v1 runs at 30 Hz.
    e.depth_path = base + ".depth.png";
    // The published archives hold PNG colour; re-encoded copies often hold JPEG.
    e.color_path = base + ".color.png";
    if (!fs::exists(e.color_path) && fs::exists(base + ".color.jpg"))
      e.color_path = base + ".color.jpg";
    e.pose_path = base + ".pose.txt";
    frames.push_back(std::move(e));
  }
  // 7-Scenes' published intrinsics when the folder has no camera-intrinsics.txt.
  PinholeCamera cam{585.0, 585.0, 320.0, 240.0, 640, 480};
  const fs::path kpath = root / "camera-intrinsics.txt";
  IntrinsicsSource source;
  if (!options.intrinsics && Present(kpath)) {
    source.file = kpath.string();
    const std::vector<double> k = ReadNumbers(kpath.string(), false);
    if (k.size() != 9) {
      throw BadDatasetError(kpath.string(), "intrinsics must be a 3x3 matrix, got " +
                                                std::to_string(k.size()) + " numbers");
    }
    cam.fx = k[0];
    cam.cx = k[2];
    cam.fy = k[4];
    cam.cy = k[5];
  }
  std::optional<Eigen::Vector3d> gravity;
  if (Present(root / "gravity-direction.txt")) {
    gravity = ReadGravity((root / "gravity-direction.txt").string());
  }
  return Finish("7scenes", dir, std::move(frames), cam, 1000.0, ColorSize::kMustMatch, gravity,
                options, source);
}

/// Guesses the kind of a folder given without "KIND:".
std::string DetectKind(const std::string& dir) {
  CheckFolder(dir);
  const fs::path root(dir);
  if (fs::exists(root / "associations.txt") || fs::exists(root / "depth.txt")) return "tum";
  if (fs::is_directory(root / "depth") && fs::is_directory(root / "intrinsic")) return "scannet";
  for (const auto& name : ListFiles(dir)) {
    if (name.rfind("frame-", 0) == 0 && name.find(".depth.png") != std::string::npos) {
      return "7scenes";
    }
  }
  throw BadDatasetError(dir, "cannot tell the dataset kind; use tum:, icl:, scannet: or 7scenes:");
}

}  // namespace

std::unique_ptr<Dataset> OpenDataset(const std::string& spec, const DatasetOptions& options) {
  if (!(options.max_time_diff_s >= 0.0)) {
    throw BadDatasetError(spec, "max_time_diff_s must be >= 0");
  }
  std::string kind, dir;
  const auto colon = spec.find(':');
  if (colon != std::string::npos) {
    kind = Lower(spec.substr(0, colon));
    dir = spec.substr(colon + 1);
  }
  const bool known = kind == "tum" || kind == "icl" || kind == "scannet" || kind == "7scenes";
  if (!known) {
    std::error_code ec;
    if (fs::is_directory(spec, ec)) {
      dir = spec;
      kind = DetectKind(dir);
    } else if (colon == std::string::npos && Present(spec)) {
      CheckFolder(spec);  // Names the problem: not a folder, symlink loop, permission denied.
    } else if (colon != std::string::npos) {
      throw BadDatasetError(
          spec, "unknown dataset kind '" + kind + "' (valid: tum, icl, scannet, 7scenes)");
    } else {
      throw BadDatasetError(spec, "expected KIND:DIR with KIND one of tum, icl, scannet, 7scenes");
    }
  }
  if (dir.empty()) throw BadDatasetError(spec, "no folder given after '" + kind + ":'");
  if (kind == "tum" || kind == "icl") return OpenTumLayout(kind, dir, options);
  if (kind == "scannet") return OpenScanNet(dir, options);
  return OpenSevenScenes(dir, options);
}

}  // namespace strux::io
