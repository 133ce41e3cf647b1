// Every bad-input case of the dataset readers: the error type and that the message names the
// file and the problem.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "io/dataset.hpp"
#include "io/image_io.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

using strux::testing::Stamp;
using strux::testing::TempDir;
using strux::testing::WriteImage;
using strux::testing::WriteText;
namespace fs = std::filesystem;

/// Runs `fn`, expects exception type E whose path is `path` and whose message contains `problem`
/// and the path.
template <typename E>
void ExpectError(const std::function<void()>& fn, const std::string& path,
                 const std::string& problem) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one naming " << path;
  } catch (const E& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << "'" << problem << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

std::string DepthPath(const std::string& dir, int i) {
  return dir + "/depth/" + Stamp(1.0 + i / 30.0) + ".png";
}
std::string RgbPath(const std::string& dir, int i) {
  return dir + "/rgb/" + Stamp(1.0 + i / 30.0 + 0.005) + ".png";
}

class TumBadFrame : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.Sub("seq");
    strux::testing::WriteSimpleTum(dir_, 3);
  }
  /// Frame 1 must fail with `problem` naming `path`; frames 0 and 2 stay readable.
  void ExpectFrame1Bad(const std::string& path, const std::string& problem,
                       const DatasetOptions& opt = {}) {
    const auto ds = OpenDataset("tum:" + dir_, opt);
    ASSERT_EQ(ds->size(), 3u);
    EXPECT_NO_THROW(ds->Read(0));
    ExpectError<BadFrameError>([&] { ds->Read(1); }, path, problem);
    EXPECT_NO_THROW(ds->Read(2));
  }
  TempDir tmp_;
  std::string dir_;
};

TEST_F(TumBadFrame, MissingDepthImage) {
  fs::remove(DepthPath(dir_, 1));
  ExpectFrame1Bad(DepthPath(dir_, 1), "file not found");
}

TEST_F(TumBadFrame, MissingColourImage) {
  fs::remove(RgbPath(dir_, 1));
  ExpectFrame1Bad(RgbPath(dir_, 1), "file not found");
}

TEST_F(TumBadFrame, CorruptDepthImage) {
  WriteText(DepthPath(dir_, 1), "this is not a png at all");
  ExpectFrame1Bad(DepthPath(dir_, 1), "cannot decode");
}

TEST_F(TumBadFrame, TruncatedDepthPng) {
  const std::string p = DepthPath(dir_, 1);
  const auto size = fs::file_size(p);
  fs::resize_file(p, size / 2);
  ExpectFrame1Bad(p, "cannot decode");
}

TEST_F(TumBadFrame, EmptyColourFile) {
  WriteText(RgbPath(dir_, 1), "");
  ExpectFrame1Bad(RgbPath(dir_, 1), "empty");
}

TEST_F(TumBadFrame, EightBitDepth) {
  WriteImage(DepthPath(dir_, 1),
             cv::Mat(strux::testing::kH, strux::testing::kW, CV_8UC1, cv::Scalar(100)));
  ExpectFrame1Bad(DepthPath(dir_, 1), "must be 16-bit single-channel, got 8-bit 1-channel");
}

TEST_F(TumBadFrame, ThreeChannelDepth) {
  WriteImage(DepthPath(dir_, 1), cv::Mat(strux::testing::kH, strux::testing::kW, CV_16UC3,
                                         cv::Scalar(5000, 5000, 5000)));
  ExpectFrame1Bad(DepthPath(dir_, 1), "got 16-bit 3-channel");
}

TEST_F(TumBadFrame, DepthOfWrongSize) {
  WriteImage(DepthPath(dir_, 1), strux::testing::DepthMat(5000, 32, 24));
  ExpectFrame1Bad(DepthPath(dir_, 1), "depth image is 32x24, expected 64x48");
}

TEST_F(TumBadFrame, ColourDepthSizeMismatch) {
  WriteImage(RgbPath(dir_, 1), strux::testing::ColorMat(1, 2, 3, 32, 24));
  ExpectFrame1Bad(RgbPath(dir_, 1), "colour image is 32x24 but depth image");
}

TEST_F(TumBadFrame, AllZeroDepth) {
  WriteImage(DepthPath(dir_, 1), cv::Mat::zeros(strux::testing::kH, strux::testing::kW, CV_16UC1));
  ExpectFrame1Bad(DepthPath(dir_, 1), "no valid pixels");
}

TEST_F(TumBadFrame, AllInvalid65535Depth) {
  WriteImage(DepthPath(dir_, 1),
             cv::Mat(strux::testing::kH, strux::testing::kW, CV_16UC1, cv::Scalar(65535)));
  ExpectFrame1Bad(DepthPath(dir_, 1), "no valid pixels");
}

TEST_F(TumBadFrame, DepthThatLooksLikeTheWrongScale) {
  // Frame 1's raw values around 330 at TUM's scale 5000 mean a median of 0.066 m, which no
  // RGB-D sensor measures: the scale must be wrong.
  WriteImage(DepthPath(dir_, 1), strux::testing::DepthMat(250));
  ExpectFrame1Bad(DepthPath(dir_, 1), "depth scale looks wrong: median 0.0");
  // The whole sequence read with a wrong --depth-scale: every frame is reported.
  DatasetOptions opt;
  opt.depth_scale = 50.0;  // 1 m at 5000 -> 100 m
  const auto ds = OpenDataset("tum:" + dir_, opt);
  ExpectError<BadFrameError>([&] { ds->Read(0); }, DepthPath(dir_, 0),
                             "with scale 50; pass --depth-scale");
  // The check can be turned off.
  opt.check_depth = false;
  EXPECT_NO_THROW(OpenDataset("tum:" + dir_, opt)->Read(0));
}

TEST_F(TumBadFrame, NonFiniteGroundTruth) {
  WriteText(dir_ + "/groundtruth.txt",
            "0.5 0 0 0 0 0 0 1\n"
            "1.02 nan 0 0 0 0 0 1\n"
            "1.05 0 0 0 0 0 0 1\n"
            "2.0 0 0 0 0 0 0 1\n");
  // Frame 0 (t = 1.0) and frame 1 (t = 1.033) are interpolated from the NaN row at 1.02;
  // frame 2 (t = 1.067) from the rows at 1.05 and 2.0.
  const auto ds = OpenDataset("tum:" + dir_);
  ExpectError<BadFrameError>([&] { ds->Read(1); }, dir_ + "/groundtruth.txt",
                             "line 2: pose has non-finite values");
  ExpectError<BadFrameError>([&] { ds->Read(0); }, dir_ + "/groundtruth.txt", "non-finite");
  ASSERT_TRUE(ds->Read(2).T_world_camera.has_value());
}

TEST_F(TumBadFrame, IndexNamesMissingFiles) {
  WriteText(dir_ + "/depth.txt", "1.0 depth/1.000000.png\n1.1 depth/missing.png\n");
  WriteText(dir_ + "/rgb.txt", "1.0 rgb/1.005000.png\n1.1 rgb/1.005000.png\n");
  const auto ds = OpenDataset("tum:" + dir_);  // opening does not touch the images
  ASSERT_EQ(ds->size(), 2u);
  EXPECT_NO_THROW(ds->Read(0));
  ExpectError<BadFrameError>([&] { ds->Read(1); }, dir_ + "/depth/missing.png", "file not found");
}

TEST(BadDataset, MissingFolder) {
  TempDir tmp;
  const std::string dir = tmp.str() + "/does_not_exist";
  for (const char* kind : {"tum:", "icl:", "scannet:", "7scenes:"}) {
    ExpectError<BadDatasetError>([&] { OpenDataset(kind + dir); }, dir, "no such folder");
  }
}

TEST(BadDataset, FolderIsAFile) {
  TempDir tmp;
  const std::string file = tmp.str() + "/file.txt";
  WriteText(file, "x");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + file); }, file, "not a folder");
}

TEST(BadDataset, UnreadableFolder) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can read any folder";
  TempDir tmp;
  const std::string dir = tmp.Sub("locked");
  strux::testing::WriteSevenScenes(dir, 1);
  fs::permissions(dir, fs::perms::none);
  ExpectError<BadDatasetError>([&] { OpenDataset("7scenes:" + dir); }, dir, "cannot read folder");
  fs::permissions(dir, fs::perms::owner_all);
}

TEST(BadDataset, BadSpec) {
  ExpectError<BadDatasetError>([] { OpenDataset("kinect:/tmp"); }, "kinect:/tmp",
                               "unknown dataset kind 'kinect'");
  ExpectError<BadDatasetError>([] { OpenDataset("no/such/folder"); }, "no/such/folder",
                               "expected KIND:DIR");
  ExpectError<BadDatasetError>([] { OpenDataset("tum:"); }, "tum:", "no folder given");
}

TEST(BadDataset, MissingIndexFiles) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 2);
  fs::remove(dir + "/depth.txt");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir,
                               "neither associations.txt nor depth.txt");
}

TEST(BadDataset, GarbledIndexFiles) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 2);
  WriteText(dir + "/rgb.txt", "# header\n1.0 rgb/a.png\nnot-a-time rgb/b.png\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/rgb.txt", "line 3");
  strux::testing::WriteSimpleTum(dir, 2);
  WriteText(dir + "/groundtruth.txt", "1.0 0 0 0 0 0 0\n");  // 7 numbers
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/groundtruth.txt",
                               "line 1: expected 'timestamp tx ty tz qx qy qz qw'");
  fs::remove(dir + "/groundtruth.txt");
  WriteText(dir + "/associations.txt", "1.0 rgb/a.png 1.0\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/associations.txt",
                               "line 1");
  fs::remove(dir + "/associations.txt");
  WriteText(dir + "/gravity.txt", "0 0\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir + "/gravity.txt",
                               "gravity must be 3 numbers");
}

TEST(BadDataset, NoFrames) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  WriteText(dir + "/depth.txt", "# nothing here\n");
  WriteText(dir + "/rgb.txt", "# nothing here\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + dir); }, dir, "no frames");
  const std::string empty7 = tmp.Sub("empty7");
  ExpectError<BadDatasetError>([&] { OpenDataset("7scenes:" + empty7); }, empty7, "no frames");
  // Colour and depth that never come within the tolerance.
  const std::string apart = tmp.Sub("apart");
  strux::testing::WriteTumSequence(apart, {1.0, 2.0}, {1.5, 2.5});
  ExpectError<BadDatasetError>([&] { OpenDataset("tum:" + apart); }, apart + "/rgb.txt",
                               "no colour image within");
}

TEST(BadDataset, ScanNetWithoutIntrinsicsOrDepth) {
  TempDir tmp;
  const std::string dir = tmp.Sub("scene");
  strux::testing::WriteScanNet(dir, {0});
  fs::remove(dir + "/intrinsic/intrinsic_depth.txt");
  ExpectError<BadDatasetError>([&] { OpenDataset("scannet:" + dir); },
                               dir + "/intrinsic/intrinsic_depth.txt", "file not found");
  // With intrinsics given on the command line the file is not needed.
  DatasetOptions opt;
  opt.intrinsics = Eigen::Vector4d(50, 50, 31.5, 23.5);
  EXPECT_NO_THROW(OpenDataset("scannet:" + dir, opt)->Read(0));
  WriteText(dir + "/intrinsic/intrinsic_depth.txt", "50 0 31.5\n0 50\n");
  ExpectError<BadDatasetError>([&] { OpenDataset("scannet:" + dir); },
                               dir + "/intrinsic/intrinsic_depth.txt", "4x4 or 3x3");
  fs::remove_all(dir + "/depth");
  ExpectError<BadDatasetError>([&] { OpenDataset("scannet:" + dir); }, dir, "no depth/ folder");
}

TEST(SevenScenesBadFrame, NonFiniteAndMalformedPoses) {
  TempDir tmp;
  const std::string dir = tmp.Sub("scene");
  strux::testing::WriteSevenScenes(dir, 3);
  WriteText(dir + "/frame-000151.pose.txt", "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  WriteText(dir + "/frame-000152.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  const auto ds = OpenDataset("7scenes:" + dir);
  EXPECT_NO_THROW(ds->Read(0));
  ExpectError<BadFrameError>([&] { ds->Read(1); }, dir + "/frame-000151.pose.txt",
                             "pose has non-finite values");
  ExpectError<BadFrameError>([&] { ds->Read(2); }, dir + "/frame-000152.pose.txt", "16 numbers");
  WriteText(dir + "/frame-000152.pose.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  ExpectError<BadFrameError>([&] { ds->Read(2); }, dir + "/frame-000152.pose.txt",
                             "not a rigid transform");
  fs::remove(dir + "/frame-000152.pose.txt");
  ExpectError<BadFrameError>([&] { ds->Read(2); }, dir + "/frame-000152.pose.txt",
                             "file not found");
}

TEST(SevenScenesBadFrame, ColourDepthSizeMismatchAndCorruptColour) {
  TempDir tmp;
  const std::string dir = tmp.Sub("scene");
  strux::testing::WriteSevenScenes(dir, 2);
  WriteImage(dir + "/frame-000151.color.png", strux::testing::ColorMat(1, 2, 3, 32, 24));
  const auto ds = OpenDataset("7scenes:" + dir);
  ExpectError<BadFrameError>([&] { ds->Read(1); }, dir + "/frame-000151.color.png",
                             "colour image is 32x24");
  WriteText(dir + "/frame-000150.color.png", "\x89PNG garbage");
  ExpectError<BadFrameError>([&] { ds->Read(0); }, dir + "/frame-000150.color.png",
                             "cannot decode");
}

TEST(ImageIo, DirectReadersNameTheFile) {
  TempDir tmp;
  const std::string p = tmp.str() + "/d.png";
  ExpectError<BadFrameError>([&] { ReadDepthImage(p, 1000); }, p, "file not found");
  WriteImage(p, strux::testing::DepthMat(1000));
  ExpectError<BadFrameError>([&] { ReadDepthImage(p, 0.0); }, p, "depth scale must be positive");
  const auto wh = ReadPngSize(p);
  ASSERT_TRUE(wh.has_value());
  EXPECT_EQ(wh->first, strux::testing::kW);
  EXPECT_EQ(wh->second, strux::testing::kH);
  const DepthImage d = ReadDepthImage(p, 1000);
  const auto median = MedianDepthM(d);
  ASSERT_TRUE(median.has_value());
  EXPECT_GT(*median, 1.0);
  EXPECT_LT(*median, 1.2);
  // Write + read round trip.
  const std::string q = tmp.str() + "/d2.png";
  WriteDepthPng(q, d);
  EXPECT_EQ(ReadDepthImage(q, 1000).raw.data, d.raw.data);
}

}  // namespace
}  // namespace strux::io
