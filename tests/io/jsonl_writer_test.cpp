// planes.jsonl records and the write-to-partial-then-rename protocol.
#include "io/jsonl_writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace {

using strux::testing::TempDir;
namespace fs = std::filesystem;

std::vector<DetectedPlane> TwoPlanes() {
  std::vector<DetectedPlane> planes(2);
  planes[0].id = 0;
  planes[0].plane_cam = {Eigen::Vector3d(0, 0, -1), 2.0};  // wall 2 m ahead
  planes[0].inlier_pixels = {1, 2, 3, 4};
  planes[0].centroid_cam = {0.1, 0.2, 2.0};
  planes[0].rmse_m = 0.004;
  planes[1].id = 1;
  planes[1].plane_cam = {Eigen::Vector3d(0, -1, 0), 1.2};  // floor 1.2 m below
  planes[1].inlier_pixels = {5, 6};
  planes[1].centroid_cam = {0.0, 1.2, 3.0};
  planes[1].rmse_m = 0.006;
  return planes;
}

TEST(PlanesRecord, HasExactlyTheDocumentedFieldsInOrder) {
  const auto planes = TwoPlanes();
  PlanesRecord r;
  r.frame = 17;
  r.timestamp = 1305031102.175304;
  r.time_ms = 3.25;
  r.planes = &planes;
  const auto j = PlanesRecordJson(r);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"frame", "timestamp", "time_ms", "planes"}));
  EXPECT_EQ(j["frame"], 17);
  EXPECT_EQ(j["timestamp"].get<double>(), 1305031102.175304);
  ASSERT_EQ(j["planes"].size(), 2u);
  std::vector<std::string> pkeys;
  for (const auto& [k, v] : j["planes"][0].items()) pkeys.push_back(k);
  EXPECT_EQ(pkeys,
            (std::vector<std::string>{"id", "normal", "d", "inliers", "centroid", "rmse_m"}));
  EXPECT_EQ(j["planes"][0]["inliers"], 4);
  EXPECT_EQ(j["planes"][1]["normal"].dump(), "[0.0,-1.0,0.0]");
  EXPECT_EQ(j["planes"][1]["d"].get<double>(), 1.2);
  EXPECT_EQ(j.dump().find('\n'), std::string::npos);
}

TEST(PlanesRecord, WorldFieldsOnlyWithAPose) {
  const auto planes = TwoPlanes();
  PlanesRecord r;
  r.planes = &planes;
  // Camera 1.5 m above the world floor z = 0, looking along world +x (camera z = world x,
  // camera y = world -z).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.2);
  r.T_world_camera = T;
  const auto j = PlanesRecordJson(r);
  std::vector<std::string> pkeys;
  for (const auto& [k, v] : j["planes"][1].items()) pkeys.push_back(k);
  EXPECT_EQ(pkeys.back(), "d_world");
  EXPECT_EQ(pkeys[pkeys.size() - 2], "normal_world");
  // The floor in the world: normal +z (toward free space), through z = 0 -> d_world = 0.
  const auto nw = j["planes"][1]["normal_world"];
  EXPECT_NEAR(nw[0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(nw[2].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["planes"][1]["d_world"].get<double>(), 0.0, 1e-12);
  const Plane expected = planes[0].plane_cam.Transformed(T);
  EXPECT_NEAR(j["planes"][0]["d_world"].get<double>(), expected.d, 1e-12);
  r.T_world_camera.reset();
  EXPECT_FALSE(PlanesRecordJson(r)["planes"][0].contains("normal_world"));
}

TEST(JsonlWriter, PartialUntilCommitThenRenamed) {
  TempDir tmp;
  const std::string dir = tmp.str() + "/out/nested";
  std::string final_path;
  {
    JsonlWriter w(dir, "planes.jsonl");
    final_path = w.final_path();
    EXPECT_TRUE(fs::exists(dir + "/planes.jsonl.partial"));
    w.Write({{"frame", 0}});
    w.Write({{"frame", 1}});
    EXPECT_FALSE(fs::exists(final_path));
    EXPECT_EQ(w.Commit(), final_path);
    EXPECT_EQ(w.lines(), 2u);
  }
  EXPECT_TRUE(fs::exists(final_path));
  EXPECT_FALSE(fs::exists(dir + "/planes.jsonl.partial"));
  std::ifstream in(final_path);
  std::string l1, l2, l3;
  std::getline(in, l1);
  std::getline(in, l2);
  EXPECT_EQ(l1, "{\"frame\":0}");
  EXPECT_EQ(l2, "{\"frame\":1}");
  EXPECT_FALSE(std::getline(in, l3));
}

TEST(JsonlWriter, UncommittedOutputIsRemovedAndStaleOutputCleared) {
  TempDir tmp;
  const std::string dir = tmp.str();
  strux::testing::WriteText(dir + "/planes.jsonl", "{\"stale\":true}\n");
  {
    JsonlWriter w(dir, "planes.jsonl");
    EXPECT_FALSE(fs::exists(dir + "/planes.jsonl"));  // an old run's file is not left around
    w.Write({{"frame", 0}});
  }  // destroyed without Commit (a failed run)
  EXPECT_FALSE(fs::exists(dir + "/planes.jsonl"));
  EXPECT_FALSE(fs::exists(dir + "/planes.jsonl.partial"));
}

TEST(JsonlWriter, UnwritableFolderNamesIt) {
  TempDir tmp;
  strux::testing::WriteText(tmp.str() + "/file", "x");
  try {
    JsonlWriter w(tmp.str() + "/file/sub", "planes.jsonl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), tmp.str() + "/file/sub");
  }
}

}  // namespace
}  // namespace strux::io
