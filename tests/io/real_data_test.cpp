// Readers on the real samples in STRUX_SHARED_DATA_DIR (skipped when absent).
#include <gtest/gtest.h>

#include <filesystem>

#include "io/dataset.hpp"
#include "io/image_io.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

TEST(RealData, Redkitchen7Scenes) {
  const std::string dir = std::string(STRUX_SHARED_DATA_DIR) + "/redkitchen-150-199";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " absent";
  const auto ds = OpenDataset("7scenes:" + dir);
  ASSERT_EQ(ds->size(), 50u);
  const PinholeCamera cam = ds->Camera();
  EXPECT_DOUBLE_EQ(cam.fx, 585.0);
  EXPECT_DOUBLE_EQ(cam.cy, 240.0);
  EXPECT_EQ(cam.width, 640);
  EXPECT_EQ(cam.height, 480);
  ASSERT_TRUE(ds->GravityWorld().has_value());
  EXPECT_NEAR(ds->GravityWorld()->norm(), 1.0, 1e-9);
  // Frame 163 holds 65535 "no measurement" pixels.
  const RgbdFrame f = ds->Read(13);
  EXPECT_EQ(f.depth_name, "frame-000163.depth.png");
  size_t n65535 = 0;
  for (uint16_t r : f.depth.raw.data) n65535 += r == 65535;
  EXPECT_GT(n65535, 0u);
  const auto median = MedianDepthM(f.depth);
  ASSERT_TRUE(median.has_value());
  EXPECT_GT(*median, 0.5);
  EXPECT_LT(*median, 5.0);
  ASSERT_TRUE(f.T_world_camera.has_value());
  EXPECT_NEAR(f.T_world_camera->linear().determinant(), 1.0, 1e-9);
  EXPECT_EQ(f.color.width, 640);
  for (size_t i = 0; i < ds->size(); i += 7) EXPECT_NO_THROW(ds->Read(i)) << i;
}

TEST(RealData, TumSingleFrame) {
  const std::string src = std::string(STRUX_SHARED_DATA_DIR) + "/single-frames/tum";
  if (!fs::is_directory(src)) GTEST_SKIP() << src << " absent";
  // The sample is two bare files; give it a TUM index in a temp folder that links to them.
  strux::testing::TempDir tmp;
  const std::string dir = tmp.Sub("tum_sample");
  fs::create_symlink(src + "/TUM_color.png", dir + "/TUM_color.png");
  fs::create_symlink(src + "/TUM_depth.png", dir + "/TUM_depth.png");
  strux::testing::WriteText(dir + "/associations.txt", "0.0 TUM_color.png 0.0 TUM_depth.png\n");
  const auto ds = OpenDataset("tum:" + dir);
  ASSERT_EQ(ds->size(), 1u);
  const RgbdFrame f = ds->Read(0);
  EXPECT_EQ(f.color_name, "TUM_color.png");
  EXPECT_EQ(f.depth.width(), 640);
  EXPECT_EQ(f.color.width, 640);
  const auto median = MedianDepthM(f.depth);
  ASSERT_TRUE(median.has_value());
  EXPECT_GT(*median, 0.3);
  EXPECT_LT(*median, 6.0);
  // Read with a millimetre scale, the same depth is implausible and reported as such.
  DatasetOptions mm;
  mm.depth_scale = 1000.0;
  try {
    OpenDataset("tum:" + dir, mm)->Read(0);
    // A median up to 6 m at scale 5000 is up to 30 m at 1000: only then is it rejected.
    EXPECT_LT(*median * 5.0, 20.0);
  } catch (const BadFrameError& e) {
    EXPECT_NE(std::string(e.what()).find("depth scale looks wrong"), std::string::npos);
  }
}

}  // namespace
}  // namespace strux::io
