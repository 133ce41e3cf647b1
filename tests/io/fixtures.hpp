#pragma once
/// \file fixtures.hpp
/// Small on-disk dataset fixtures written by the tests themselves (TUM, ScanNet, 7-Scenes
/// layouts) into a temporary folder that is removed afterwards.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace strux::testing {

namespace fs = std::filesystem;

/// Runs `fn`, expecting an E (an io::InputError type) whose path is `path` and whose message holds
/// every `parts`.
template <typename E>
void ExpectError(const std::function<void()>& fn, const std::string& path,
                 const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one naming " << path;
  } catch (const E& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    for (const auto& p : parts) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "'" << p << "' not in " << e.what();
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

/// A fresh temporary folder, removed (recursively) on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "io") {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        "strux_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    if (info != nullptr) name += std::string("_") + info->name();
    path_ = fs::temp_directory_path() / name;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// The folder, or `sub` inside it (created).
  std::string Sub(const std::string& sub) const {
    fs::create_directories(path_ / sub);
    return (path_ / sub).string();
  }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

/// The whole file at `path` ("" when missing).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

constexpr int kW = 64;
constexpr int kH = 48;

/// Depth fixture: raw(u, v) = base_raw + u + 2 v, so every pixel's value is known.
inline cv::Mat DepthMat(uint16_t base_raw, int w = kW, int h = kH) {
  cv::Mat m(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) m.at<uint16_t>(v, u) = static_cast<uint16_t>(base_raw + u + 2 * v);
  return m;
}

/// Colour fixture: constant BGR colour (b, g, r), so the RGB conversion can be checked.
inline cv::Mat ColorMat(uint8_t b, uint8_t g, uint8_t r, int w = kW, int h = kH) {
  return cv::Mat(h, w, CV_8UC3, cv::Scalar(b, g, r));
}

inline void WriteImage(const std::string& path, const cv::Mat& m) {
  fs::create_directories(fs::path(path).parent_path());
  ASSERT_TRUE(cv::imwrite(path, m)) << path;
}

inline std::string Stamp(double t) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

/// A TUM-layout sequence: depth/<t>.png and rgb/<t>.png with the given timestamps, rgb.txt and
/// depth.txt. Depth of depth frame i: DepthMat(5000 + 500 i) (1.0 m + 0.1 m i at scale 5000).
/// Colour of rgb frame j: BGR (j, 100, 200).
inline void WriteTumSequence(const std::string& dir, const std::vector<double>& depth_t,
                             const std::vector<double>& rgb_t) {
  std::string depth_txt = "# depth maps\n# file: 'fixture'\n# timestamp filename\n";
  for (size_t i = 0; i < depth_t.size(); ++i) {
    const std::string name = "depth/" + Stamp(depth_t[i]) + ".png";
    WriteImage(dir + "/" + name, DepthMat(static_cast<uint16_t>(5000 + 500 * i)));
    depth_txt += Stamp(depth_t[i]) + " " + name + "\n";
  }
  std::string rgb_txt = "# color images\n# timestamp filename\n";
  for (size_t j = 0; j < rgb_t.size(); ++j) {
    const std::string name = "rgb/" + Stamp(rgb_t[j]) + ".png";
    WriteImage(dir + "/" + name, ColorMat(static_cast<uint8_t>(j), 100, 200));
    rgb_txt += Stamp(rgb_t[j]) + " " + name + "\n";
  }
  WriteText(dir + "/depth.txt", depth_txt);
  WriteText(dir + "/rgb.txt", rgb_txt);
}

/// A simple TUM sequence of `n` frames at 30 Hz from t = 1.0, colour 5 ms after depth.
inline std::vector<double> Times(int n, double t0 = 1.0, double dt = 1.0 / 30.0) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(t0 + dt * i);
  return t;
}
inline void WriteSimpleTum(const std::string& dir, int n = 4) {
  std::vector<double> rgb = Times(n);
  for (auto& t : rgb) t += 0.005;
  WriteTumSequence(dir, Times(n), rgb);
}

/// A 4x4 row-major pose file.
inline void WritePoseMatrix(const std::string& path, const Eigen::Matrix4d& M) {
  std::string s;
  char buf[64];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), "%.9g%s", M(r, c), c == 3 ? "\n" : " ");
      s += buf;
    }
  }
  WriteText(path, s);
}

/// Pose of fixture frame i: rotation about z by 10 i degrees, translation (0.1 i, 0.2, 1.0).
inline Eigen::Isometry3d FixturePose(int i) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(i * 10.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = Eigen::Vector3d(0.1 * i, 0.2, 1.0);
  return T;
}

/// A ScanNet export with frames `ids`: colour (color_w x color_h JPEG), depth 64x48 in mm
/// (DepthMat(1000 + 100 i)), pose/N.txt = FixturePose(i), intrinsic_depth.txt (fx 50, fy 51,
/// cx 31.5, cy 23.5).
inline void WriteScanNet(const std::string& dir, const std::vector<int>& ids, int color_w = 128,
                         int color_h = 96) {
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::string n = std::to_string(ids[i]);
    WriteImage(dir + "/color/" + n + ".jpg", ColorMat(10, 100, 200, color_w, color_h));
    WriteImage(dir + "/depth/" + n + ".png", DepthMat(static_cast<uint16_t>(1000 + 100 * i)));
    WritePoseMatrix(dir + "/pose/" + n + ".txt", FixturePose(static_cast<int>(i)).matrix());
  }
  WriteText(dir + "/intrinsic/intrinsic_depth.txt", "50 0 31.5 0\n0 51 23.5 0\n0 0 1 0\n0 0 0 1\n");
}

/// A 7-Scenes folder of `n` frames starting at number `first`: depth in mm
/// (DepthMat(1200 + 100 i), pixel (0,0) set to 65535), colour BGR (i, 50, 150),
/// pose FixturePose(i), camera-intrinsics.txt (fx 58.5, fy 58.6, cx 32, cy 24), gravity.
inline void WriteSevenScenes(const std::string& dir, int n, int first = 150) {
  for (int i = 0; i < n; ++i) {
    char base[64];
    std::snprintf(base, sizeof(base), "/frame-%06d", first + i);
    cv::Mat d = DepthMat(static_cast<uint16_t>(1200 + 100 * i));
    d.at<uint16_t>(0, 0) = 65535;
    WriteImage(dir + base + ".depth.png", d);
    WriteImage(dir + base + ".color.png", ColorMat(static_cast<uint8_t>(i), 50, 150));
    WritePoseMatrix(dir + base + ".pose.txt", FixturePose(i).matrix());
  }
  WriteText(dir + "/camera-intrinsics.txt", "58.5 0 32\n0 58.6 24\n0 0 1\n");
  WriteText(dir + "/gravity-direction.txt", "0\n0\n-2\n");
}

}  // namespace strux::testing
