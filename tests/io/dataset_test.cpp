// Dataset readers on fixture sequences written by the tests (TUM, ICL, ScanNet, 7-Scenes).
#include "io/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/trajectory.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

using strux::testing::TempDir;
using strux::testing::WriteText;
namespace fs = std::filesystem;

TEST(TumDataset, ReadsFramesDepthColourAndNames) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 3);
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 3u);
  const RgbdFrame f = ds->Read(1);
  EXPECT_EQ(f.index, 1u);
  EXPECT_NEAR(f.timestamp, 1.0 + 1.0 / 30.0, 1e-6);
  EXPECT_EQ(f.depth_name, strux::testing::Stamp(1.0 + 1.0 / 30.0) + ".png");
  EXPECT_EQ(f.color_name, strux::testing::Stamp(1.0 + 1.0 / 30.0 + 0.005) + ".png");
  ASSERT_EQ(f.depth.width(), strux::testing::kW);
  ASSERT_EQ(f.depth.height(), strux::testing::kH);
  EXPECT_DOUBLE_EQ(f.depth.depth_scale, 5000.0);
  // raw(u, v) = 5000 + 500 i + u + 2 v for depth frame i = 1.
  EXPECT_EQ(f.depth.raw.at(7, 5), 5500 + 7 + 10);
  EXPECT_NEAR(f.depth.MetresAt(0), 5500 / 5000.0, 1e-6);
  // Colour comes back as RGB: the fixture wrote BGR (j, 100, 200) for rgb frame j = 1.
  ASSERT_EQ(f.color.channels, 3);
  EXPECT_EQ(f.color.at(3, 3, 0), 200);
  EXPECT_EQ(f.color.at(3, 3, 1), 100);
  EXPECT_EQ(f.color.at(3, 3, 2), 1);
  EXPECT_FALSE(f.T_world_camera.has_value());
  EXPECT_EQ(f.camera.width, strux::testing::kW);
  EXPECT_EQ(ds->Camera().height, strux::testing::kH);
  EXPECT_NE(ds->Describe().find("3 frames"), std::string::npos);
  EXPECT_FALSE(ds->GravityWorld().has_value());
}

TEST(TumDataset, AssociatesByNearestTimestampWithinTolerance) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  // Depth at 1.0, 1.1, 1.2, 1.3. Colour: 1.004 (ok), 1.119 (ok, 19 ms), 1.23 (30 ms: too far
  // at 20 ms tolerance), 1.297 and 1.305 (both near 1.3: the nearer one wins).
  // (Index files must list increasing timestamps; io_hardening_tests checks the error.)
  strux::testing::WriteTumSequence(dir, {1.0, 1.1, 1.2, 1.3}, {1.004, 1.119, 1.23, 1.297, 1.305});
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 3u);
  EXPECT_NEAR(ds->Read(0).timestamp, 1.0, 1e-9);
  EXPECT_NEAR(ds->Read(1).timestamp, 1.1, 1e-9);
  EXPECT_NEAR(ds->Read(2).timestamp, 1.3, 1e-9);
  EXPECT_EQ(ds->Read(2).color_name, strux::testing::Stamp(1.297) + ".png");
  // rgb frame 3 (1.297) has BGR blue = 3.
  EXPECT_EQ(ds->Read(2).color.at(0, 0, 2), 3);

  DatasetOptions wide;
  wide.max_time_diff_s = 0.05;
  EXPECT_EQ(OpenDataset("tum:" + dir, wide)->size(), 4u);
}

TEST(TumDataset, AssociationIsOneToOne) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  // Two depth frames 10 ms either side of one colour frame: only the nearer one is paired.
  strux::testing::WriteTumSequence(dir, {2.0, 2.012}, {2.009});
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 1u);
  EXPECT_NEAR(ds->Read(0).timestamp, 2.012, 1e-9);
}

TEST(TumDataset, UsesAssociationsFileInEitherColumnOrder) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteTumSequence(dir, {1.0, 1.1}, {1.0, 1.1});
  // associations.txt takes precedence over rgb.txt/depth.txt; it lists only the second frame.
  WriteText(dir + "/associations.txt",
            "# rgb first\n1.100000 rgb/1.100000.png 1.100000 "
            "depth/1.100000.png\n");
  auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 1u);
  EXPECT_EQ(ds->Read(0).depth_name, "1.100000.png");
  EXPECT_EQ(ds->Read(0).depth.raw.at(0, 0), 5500);  // depth frame 1
  // ICL-NUIM style: depth first.
  WriteText(dir + "/associations.txt",
            "1.000000 depth/1.000000.png 1.000000 rgb/1.000000.png\n"
            "1.100000 depth/1.100000.png 1.100000 rgb/1.100000.png\n");
  ds = OpenDataset("icl:" + dir);
  ASSERT_EQ(ds->size(), 2u);
  const RgbdFrame f = ds->Read(1);
  EXPECT_EQ(f.depth.raw.at(0, 0), 5500);
  EXPECT_EQ(f.color.at(0, 0, 2), 1);  // rgb frame 1
  EXPECT_DOUBLE_EQ(f.camera.fx, 481.2);
  EXPECT_DOUBLE_EQ(f.camera.fy, -480.0);
  EXPECT_DOUBLE_EQ(f.depth.depth_scale, 5000.0);
}

TEST(TumDataset, InterpolatesGroundTruthAtDepthTimes) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteTumSequence(dir, {0.5, 1.0, 1.2, 2.0}, {0.5, 1.0, 1.2, 2.0});
  // GT from 0.9 to 1.5: translation (0,0,0) -> (1,2,3), rotation 0 -> 90 deg about z.
  const double s = std::sqrt(0.5);
  WriteText(dir + "/groundtruth.txt",
            "# timestamp tx ty tz qx qy qz qw\n"
            "0.9 0 0 0 0 0 0 1\n"
            "1.5 1 2 3 0 0 " +
                std::to_string(s) + " " + std::to_string(s) + "\n");
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 4u);
  EXPECT_FALSE(ds->Read(0).T_world_camera.has_value());  // 0.5 < 0.9: outside the GT range
  EXPECT_FALSE(ds->Read(3).T_world_camera.has_value());  // 2.0 > 1.5
  for (size_t i : {1u, 2u}) {
    const RgbdFrame f = ds->Read(i);
    ASSERT_TRUE(f.T_world_camera.has_value()) << i;
    const double a = (f.timestamp - 0.9) / 0.6;
    EXPECT_TRUE(f.T_world_camera->translation().isApprox(a * Eigen::Vector3d(1, 2, 3), 1e-6));
    const Eigen::AngleAxisd aa(f.T_world_camera->linear());
    EXPECT_NEAR(aa.angle(), a * M_PI / 2, 1e-6);
    EXPECT_NEAR(std::abs(aa.axis().z()), 1.0, 1e-9);
  }
}

TEST(Trajectory, SlerpTakesShortestPathAndExactSamples) {
  TempDir tmp;
  // q and -q are the same rotation: interpolating 10 deg -> 30 deg given as -q must not swing
  // the long way round.
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond q2(Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitX()));
  std::vector<StampedPose> samples(2);
  samples[0].timestamp = 0.0;
  samples[0].q_world_camera = q1;
  samples[1].timestamp = 1.0;
  samples[1].q_world_camera = Eigen::Quaterniond(-q2.coeffs());
  const std::string path = tmp.str() + "/traj.txt";
  WriteTumTrajectory(path, samples);
  const Trajectory traj = ReadTumTrajectory(path);
  ASSERT_EQ(traj.samples.size(), 2u);
  const auto mid = InterpolatePose(traj, 0.5);
  ASSERT_TRUE(mid.T_world_camera.has_value());
  EXPECT_NEAR(Eigen::AngleAxisd(mid.T_world_camera->linear()).angle(), 20 * M_PI / 180, 1e-6);
  const auto end = InterpolatePose(traj, 1.0);
  ASSERT_TRUE(end.T_world_camera.has_value());
  EXPECT_TRUE(end.T_world_camera->linear().isApprox(q2.toRotationMatrix(), 1e-6));
  EXPECT_FALSE(InterpolatePose(traj, 1.0001).T_world_camera.has_value());
}

TEST(TumDataset, IntrinsicsFromFolderName) {
  TempDir tmp;
  struct Case {
    const char* folder;
    double fx, fy, cx, cy;
  };
  const Case cases[] = {{"rgbd_dataset_freiburg1_desk", 517.3, 516.5, 318.6, 255.3},
                        {"fr2_xyz", 520.9, 521.0, 325.1, 249.7},
                        {"rgbd_dataset_Freiburg3_long_office", 535.4, 539.2, 320.1, 247.6},
                        {"my_room", 525.0, 525.0, 319.5, 239.5}};
  for (const Case& c : cases) {
    const std::string dir = tmp.Sub(c.folder);
    strux::testing::WriteSimpleTum(dir, 1);
    for (const std::string& spec : {"tum:" + dir, "tum:" + dir + "/"}) {
      const PinholeCamera cam = OpenDataset(spec)->Camera();
      EXPECT_DOUBLE_EQ(cam.fx, c.fx) << spec;
      EXPECT_DOUBLE_EQ(cam.fy, c.fy) << spec;
      EXPECT_DOUBLE_EQ(cam.cx, c.cx) << spec;
      EXPECT_DOUBLE_EQ(cam.cy, c.cy) << spec;
    }
  }
}

TEST(TumDataset, OptionsOverrideIntrinsicsAndDepthScale) {
  TempDir tmp;
  const std::string dir = tmp.Sub("rgbd_dataset_freiburg1_desk");
  strux::testing::WriteSimpleTum(dir, 2);
  DatasetOptions opt;
  opt.intrinsics = Eigen::Vector4d(60, 61, 31.5, 23.5);
  opt.depth_scale = 1000.0;
  opt.load_color = false;
  const auto ds = OpenDataset("tum:" + dir, opt);
  const RgbdFrame f = ds->Read(0);
  EXPECT_DOUBLE_EQ(f.camera.fx, 60);
  EXPECT_DOUBLE_EQ(f.camera.fy, 61);
  EXPECT_DOUBLE_EQ(f.camera.cx, 31.5);
  EXPECT_DOUBLE_EQ(f.camera.cy, 23.5);
  EXPECT_EQ(f.camera.width, strux::testing::kW);
  EXPECT_DOUBLE_EQ(f.depth.depth_scale, 1000.0);
  EXPECT_NEAR(f.depth.MetresAt(0), 5.0, 1e-6);
  EXPECT_TRUE(f.color.empty());  // load_color = false
  EXPECT_FALSE(f.color_name.empty());
}

TEST(TumDataset, IntrinsicsTxtBeatsFolderNameAndLosesToOverride) {
  TempDir tmp;
  // A Freiburg-1 folder name would guess fx = 517.3: intrinsics.txt (strux synth's format) wins.
  const std::string dir = tmp.Sub("rgbd_dataset_freiburg1_desk");
  strux::testing::WriteSimpleTum(dir, 1);
  WriteText(dir + "/intrinsics.txt",
            "# fx fy cx cy width height (pixels)\n300.500000 301.250000 31.000000 22.750000 "
            "64 48\n");
  const PinholeCamera cam = OpenDataset("tum:" + dir)->Camera();
  EXPECT_DOUBLE_EQ(cam.fx, 300.5);
  EXPECT_DOUBLE_EQ(cam.fy, 301.25);
  EXPECT_DOUBLE_EQ(cam.cx, 31.0);
  EXPECT_DOUBLE_EQ(cam.cy, 22.75);
  EXPECT_EQ(OpenDataset("tum:" + dir)->Read(0).camera.fx, 300.5);
  DatasetOptions opt;
  opt.intrinsics = Eigen::Vector4d(60, 61, 31.5, 23.5);
  EXPECT_DOUBLE_EQ(OpenDataset("tum:" + dir, opt)->Camera().fx, 60);
  // Four numbers (no size) are accepted too; the size then comes from the depth images.
  WriteText(dir + "/intrinsics.txt", "400 401 30 20\n");
  const PinholeCamera four = OpenDataset("tum:" + dir)->Camera();
  EXPECT_DOUBLE_EQ(four.fy, 401);
  EXPECT_EQ(four.width, strux::testing::kW);
}

TEST(TumDataset, MalformedIntrinsicsTxtNamesTheFile) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 1);
  for (const char* text : {"300 301 31\n", "300 abc 31 22\n", "0 300 31 22 64 48\n"}) {
    WriteText(dir + "/intrinsics.txt", text);
    try {
      OpenDataset("tum:" + dir);
      ADD_FAILURE() << "accepted intrinsics.txt '" << text << "'";
    } catch (const BadDatasetError& e) {
      EXPECT_NE(std::string(e.what()).find("intrinsics.txt"), std::string::npos) << e.what();
    }
  }
}

TEST(TumDataset, ReadsGravityAndDepthOnlySequences) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 2);
  WriteText(dir + "/gravity.txt", "0 0 -9.81\n");
  fs::remove(dir + "/rgb.txt");
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_TRUE(ds->GravityWorld().has_value());
  EXPECT_TRUE(ds->GravityWorld()->isApprox(Eigen::Vector3d(0, 0, -1)));
  ASSERT_EQ(ds->size(), 2u);
  EXPECT_TRUE(ds->Read(1).color.empty());
  EXPECT_EQ(ds->Read(1).color_name, "");
}

/// groundtruth.txt covering the fixture's frames (WriteSimpleTum: t = 1.0 s + i / 30).
void WriteGroundTruth(const std::string& dir, double t0 = 0.5, double t1 = 2.0) {
  WriteText(dir + "/groundtruth.txt",
            "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n" + std::to_string(t0) +
                " 1.3 0.6 1.6 0 0 0 1\n" + std::to_string(t1) + " 1.4 0.6 1.6 0 0 0 1\n");
}

TEST(TumDataset, FreiburgGroundTruthIsInAZUpMotionCaptureFrame) {
  TempDir tmp;
  for (const char* name : {"rgbd_dataset_freiburg1_desk", "rgbd_dataset_freiburg2_pioneer_360",
                           "RGBD_Dataset_Freiburg3_long_office_household"}) {
    const std::string dir = tmp.Sub(name);
    strux::testing::WriteSimpleTum(dir, 2);
    WriteGroundTruth(dir);
    for (const std::string& spec : {"tum:" + dir, "tum:" + dir + "/"}) {
      const auto ds = OpenDataset(spec);
      ASSERT_TRUE(ds->Read(0).T_world_camera.has_value()) << spec;
      ASSERT_TRUE(ds->GravityWorld().has_value()) << spec;
      EXPECT_TRUE(ds->GravityWorld()->isApprox(Eigen::Vector3d(0, 0, -1))) << spec;
    }
    // A gravity.txt beats the assumption; the option turns it off.
    WriteText(dir + "/gravity.txt", "0 -2 0\n");
    EXPECT_TRUE(OpenDataset("tum:" + dir)->GravityWorld()->isApprox(Eigen::Vector3d(0, -1, 0)));
    fs::remove(dir + "/gravity.txt");
    DatasetOptions off;
    off.tum_mocap_gravity = false;
    EXPECT_FALSE(OpenDataset("tum:" + dir, off)->GravityWorld().has_value());
  }
}

TEST(TumDataset, MotionCaptureGravityNeedsFreiburgGroundTruthPoses) {
  TempDir tmp;
  auto gravity = [&](const std::string& spec) { return OpenDataset(spec)->GravityWorld(); };
  // No ground truth: no poses, no world frame.
  const std::string fr1 = tmp.Sub("rgbd_dataset_freiburg1_xyz");
  strux::testing::WriteSimpleTum(fr1, 2);
  EXPECT_FALSE(gravity("tum:" + fr1).has_value());
  // Ground truth that covers no frame (10 s to 20 s): the poses are not used.
  WriteGroundTruth(fr1, 10.0, 20.0);
  EXPECT_FALSE(OpenDataset("tum:" + fr1)->Read(0).T_world_camera.has_value());
  EXPECT_FALSE(gravity("tum:" + fr1).has_value());
  // Not a Freiburg sequence folder, or read as ICL-NUIM: the frame of the poses is unknown.
  for (const char* name : {"fr1_desk", "my_rgbd_dataset_freiburg1_desk", "rgbd_dataset_freiburg4_x",
                           "rgbd_dataset_freiburg"}) {
    const std::string dir = tmp.Sub(name);
    strux::testing::WriteSimpleTum(dir, 2);
    WriteGroundTruth(dir);
    ASSERT_TRUE(OpenDataset("tum:" + dir)->Read(0).T_world_camera.has_value()) << name;
    EXPECT_FALSE(gravity("tum:" + dir).has_value()) << name;
  }
  const std::string icl = tmp.Sub("rgbd_dataset_freiburg2_desk");
  strux::testing::WriteSimpleTum(icl, 2);
  WriteGroundTruth(icl);
  EXPECT_FALSE(gravity("icl:" + icl).has_value());
  EXPECT_TRUE(gravity("tum:" + icl).has_value());
  // A Freiburg folder posed by an ICL-NUIM trajectory file is not the motion-capture frame.
  fs::remove(icl + "/groundtruth.txt");
  WriteText(icl + "/traj0.gt.freiburg", "0.5 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n");
  ASSERT_TRUE(OpenDataset("tum:" + icl)->Read(0).T_world_camera.has_value());
  EXPECT_FALSE(gravity("tum:" + icl).has_value());
}

TEST(TumDataset, IsLazy) {
  TempDir tmp;
  const std::string dir = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(dir, 4);
  const auto ds = OpenDataset("tum:" + dir);
  // Remove a later frame's images after opening: earlier frames still read, the removed one
  // fails only when it is read.
  fs::remove(dir + "/depth/" + strux::testing::Stamp(1.0 + 3.0 / 30.0) + ".png");
  fs::remove(dir + "/rgb/" + strux::testing::Stamp(1.0 + 2.0 / 30.0 + 0.005) + ".png");
  EXPECT_NO_THROW(ds->Read(0));
  EXPECT_NO_THROW(ds->Read(1));
  EXPECT_THROW(ds->Read(2), BadFrameError);
  EXPECT_THROW(ds->Read(3), BadFrameError);
  EXPECT_THROW(ds->Read(99), BadFrameError);
  // Without colour, the frame whose colour is gone is readable.
  DatasetOptions no_color;
  no_color.load_color = false;
  EXPECT_NO_THROW(OpenDataset("tum:" + dir, no_color)->Read(2));
}

TEST(TumDataset, OpensALongIndexWithoutTouchingImages) {
  // 20,000 frames listed, no image on disk: opening parses the index only; each frame fails
  // only when it is read.
  TempDir tmp;
  const std::string dir = tmp.Sub("long");
  std::string depth, rgb;
  for (int i = 0; i < 20000; ++i) {
    const std::string t = strux::testing::Stamp(100.0 + i / 30.0);
    depth += t + " depth/" + t + ".png\n";
    rgb += t + " rgb/" + t + ".png\n";
  }
  WriteText(dir + "/depth.txt", depth);
  WriteText(dir + "/rgb.txt", rgb);
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 20000u);
  EXPECT_THROW(ds->Read(19999), BadFrameError);
}

TEST(IclDataset, DefaultsAndAutoDetection) {
  TempDir tmp;
  const std::string dir = tmp.Sub("living_room_traj0");
  strux::testing::WriteSimpleTum(dir, 2);
  const auto icl = OpenDataset("icl:" + dir);
  EXPECT_DOUBLE_EQ(icl->Camera().fx, 481.2);
  EXPECT_DOUBLE_EQ(icl->Camera().fy, -480.0);
  EXPECT_DOUBLE_EQ(icl->Camera().cx, 319.5);
  EXPECT_DOUBLE_EQ(icl->Camera().cy, 239.5);
  // ICL-NUIM ships its TUM-format ground truth as a single *.gt.freiburg file.
  WriteText(dir + "/livingRoom0.gt.freiburg", "0 0 0 0 0 0 0 1\n5 1 0 0 0 0 0 1\n");
  const auto with_gt = OpenDataset("icl:" + dir);
  const RgbdFrame f = with_gt->Read(0);
  ASSERT_TRUE(f.T_world_camera.has_value());
  EXPECT_NEAR(f.T_world_camera->translation().x(), 1.0 / 5.0, 1e-9);  // t = 1.0
  // A bare folder is recognized by its layout (TUM here).
  const auto bare = OpenDataset(dir);
  EXPECT_EQ(bare->size(), 2u);
  EXPECT_DOUBLE_EQ(bare->Camera().fx, 525.0);
}

TEST(ScanNetDataset, ReadsPosesIntrinsicsAndResizesColour) {
  TempDir tmp;
  const std::string dir = tmp.Sub("scene0000_00");
  strux::testing::WriteScanNet(dir, {0, 1, 2, 10});
  const auto ds = OpenDataset("scannet:" + dir);
  ASSERT_EQ(ds->size(), 4u);
  const PinholeCamera cam = ds->Camera();
  EXPECT_DOUBLE_EQ(cam.fx, 50);
  EXPECT_DOUBLE_EQ(cam.fy, 51);
  EXPECT_DOUBLE_EQ(cam.cx, 31.5);
  EXPECT_DOUBLE_EQ(cam.cy, 23.5);
  ASSERT_TRUE(ds->GravityWorld().has_value());
  EXPECT_TRUE(ds->GravityWorld()->isApprox(Eigen::Vector3d(0, 0, -1)));
  // Numeric order: 0, 1, 2, 10 (not 0, 1, 10, 2).
  const RgbdFrame f = ds->Read(3);
  EXPECT_EQ(f.depth_name, "10.png");
  EXPECT_EQ(f.color_name, "10.jpg");
  EXPECT_DOUBLE_EQ(f.depth.depth_scale, 1000.0);
  EXPECT_EQ(f.depth.raw.at(0, 0), 1300);
  // Colour 128x96 resized to the depth resolution; JPEG keeps the flat colour within a few levels.
  ASSERT_EQ(f.color.width, strux::testing::kW);
  ASSERT_EQ(f.color.height, strux::testing::kH);
  EXPECT_NEAR(f.color.at(10, 10, 0), 200, 4);
  EXPECT_NEAR(f.color.at(10, 10, 2), 10, 4);
  ASSERT_TRUE(f.T_world_camera.has_value());
  EXPECT_TRUE(f.T_world_camera->isApprox(strux::testing::FixturePose(3), 1e-6));
  EXPECT_NEAR(f.timestamp, 10 / 30.0, 1e-9);
}

TEST(ScanNetDataset, InvalidPoseIsABadFrame) {
  TempDir tmp;
  const std::string dir = tmp.Sub("scene");
  strux::testing::WriteScanNet(dir, {0, 1});
  WriteText(dir + "/pose/1.txt",
            "-inf -inf -inf -inf\n-inf -inf -inf -inf\n"
            "-inf -inf -inf -inf\n-inf -inf -inf -inf\n");
  const auto ds = OpenDataset("scannet:" + dir);
  EXPECT_NO_THROW(ds->Read(0));
  try {
    ds->Read(1);
    FAIL() << "expected BadFrameError";
  } catch (const BadFrameError& e) {
    EXPECT_EQ(e.path(), dir + "/pose/1.txt");
    EXPECT_NE(std::string(e.what()).find("pose has non-finite values"), std::string::npos);
  }
}

TEST(SevenScenesDataset, ReadsLayout) {
  TempDir tmp;
  const std::string dir = tmp.Sub("redkitchen");
  strux::testing::WriteSevenScenes(dir, 3);
  const auto ds = OpenDataset("7scenes:" + dir);
  ASSERT_EQ(ds->size(), 3u);
  EXPECT_DOUBLE_EQ(ds->Camera().fx, 58.5);
  EXPECT_DOUBLE_EQ(ds->Camera().fy, 58.6);
  EXPECT_DOUBLE_EQ(ds->Camera().cx, 32);
  EXPECT_DOUBLE_EQ(ds->Camera().cy, 24);
  ASSERT_TRUE(ds->GravityWorld().has_value());
  EXPECT_TRUE(ds->GravityWorld()->isApprox(Eigen::Vector3d(0, 0, -1)));
  const RgbdFrame f = ds->Read(2);
  EXPECT_EQ(f.depth_name, "frame-000152.depth.png");
  EXPECT_EQ(f.color_name, "frame-000152.color.png");
  EXPECT_FALSE(DepthImage::IsValid(f.depth.raw.at(0, 0)));  // 65535
  EXPECT_EQ(f.depth.MetresAt(0), 0.0f);
  EXPECT_EQ(f.depth.raw.at(1, 0), 1401);
  EXPECT_EQ(f.color.at(0, 0, 2), 2);
  ASSERT_TRUE(f.T_world_camera.has_value());
  EXPECT_TRUE(f.T_world_camera->isApprox(strux::testing::FixturePose(2), 1e-6));
  EXPECT_EQ(OpenDataset(dir)->size(), 3u);  // auto-detected
}

}  // namespace
}  // namespace strux::io
