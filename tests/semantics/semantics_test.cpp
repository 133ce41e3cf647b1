#include <gtest/gtest.h>

#include "strux/semantics/class_map.hpp"
#include "strux/semantics/semantic_planes.hpp"
#include "tests/semantics/labelled_scene.hpp"

namespace strux::semantics {
namespace {

using testing::KitchenPose;
using testing::KitchenScene;
using testing::RenderLabelled;

PinholeCamera SmallCamera() { return PinholeCamera{}.Scaled(320, 240); }

TEST(ClassMap, EveryPresetValidatesAndKeepsItsName) {
  for (const auto& name : ClassMap::PresetNames()) {
    const ClassMap m = ClassMap::Preset(name);
    EXPECT_EQ(m.name, name);
    EXPECT_NO_THROW(m.Validate());
    const auto table = m.Table();
    ASSERT_EQ(static_cast<int>(table.size()), m.num_classes);
    for (const int w : m.wall) EXPECT_EQ(m.Classify(w), SemanticClass::kWall);
    for (const int f : m.floor) EXPECT_EQ(m.Classify(f), SemanticClass::kFloor);
    for (const int c : m.ceiling) EXPECT_EQ(m.Classify(c), SemanticClass::kCeiling);
    // Table and Classify agree everywhere.
    for (int id = 0; id < m.num_classes; ++id) EXPECT_EQ(table[id], m.Classify(id)) << id;
    EXPECT_THROW(m.Classify(m.num_classes), std::out_of_range);
  }
}

TEST(ClassMap, PresetIdsMatchTheLabelSets) {
  const auto ade = ClassMap::Preset("ade20k");
  EXPECT_EQ(ade.Classify(0), SemanticClass::kWall);
  EXPECT_EQ(ade.Classify(3), SemanticClass::kFloor);
  EXPECT_EQ(ade.Classify(5), SemanticClass::kCeiling);
  EXPECT_EQ(ade.Classify(15), SemanticClass::kOther);  // table
  const auto nyu = ClassMap::Preset("nyu40");
  EXPECT_EQ(nyu.Classify(1), SemanticClass::kWall);
  EXPECT_EQ(nyu.Classify(2), SemanticClass::kFloor);
  EXPECT_EQ(nyu.Classify(22), SemanticClass::kCeiling);
  EXPECT_EQ(nyu.Classify(0), SemanticClass::kNone);
  EXPECT_EQ(nyu.Classify(7), SemanticClass::kOther);
  const auto coco = ClassMap::Preset("coco-panoptic");
  EXPECT_EQ(coco.num_classes, 133);
  EXPECT_EQ(coco.Classify(131), SemanticClass::kWall);   // wall-other-merged
  EXPECT_EQ(coco.Classify(122), SemanticClass::kFloor);  // floor-other-merged
  EXPECT_EQ(coco.Classify(121), SemanticClass::kOther);  // table-merged
  const auto scannet = ClassMap::Preset("scannet-raw");
  EXPECT_EQ(scannet.Classify(1), SemanticClass::kWall);
  EXPECT_EQ(scannet.Classify(3), SemanticClass::kFloor);
  EXPECT_EQ(scannet.Classify(2), SemanticClass::kOther);  // chair
}

TEST(ClassMap, BadMapsAndNamesThrow) {
  EXPECT_THROW(ClassMap::Preset("cityscapes"), std::invalid_argument);
  ClassMap m;
  m.num_classes = 4;
  m.wall = {1};
  m.floor = {4};
  EXPECT_THROW(m.Validate(), std::invalid_argument);  // id out of range
  m.floor = {1};
  EXPECT_THROW(m.Validate(), std::invalid_argument);  // listed twice
  m.floor = {2};
  EXPECT_NO_THROW(m.Validate());
}

TEST(SemanticClass, NamesRoundTrip) {
  for (const auto& [value, name] : EnumNames<SemanticClass>::kTable) {
    EXPECT_EQ(ToString(value), name);
    EXPECT_EQ(FromString<SemanticClass>(name), value);
  }
  EXPECT_THROW(FromString<SemanticClass>("table"), std::invalid_argument);
}

TEST(SemanticPlanesConfig, RejectsBadValues) {
  SemanticPlanesConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.sample_angle_deg = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = {};
  c.min_confidence = 1.5;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  // The depth range is the shared sensor's, validated by the extractor.
  SensorConfig sensor;
  sensor.max_depth_m = 0.1;
  EXPECT_THROW(SemanticPlaneExtractor({}, ClassMap::Preset("nyu40"), sensor),
               std::invalid_argument);
}

/// The kitchen seen by the camera: walls and floor come back as labelled planes close to the
/// truth; furniture gives no semantic plane.
TEST(SemanticPlaneExtractor, RecoversLabelledPlanesOfTheRoom) {
  const auto scene = KitchenScene();
  const auto cam = SmallCamera();
  const auto pose = KitchenPose();
  const auto lf = RenderLabelled(scene, cam, pose, 0, 0.05);
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  const auto res = ex.Extract(lf.labels, lf.frame.depth, cam, 0);
  ASSERT_TRUE(res.has_segmentation);
  ASSERT_EQ(res.class_image.width, cam.width);
  int floors = 0, walls = 0;
  for (const auto& sp : res.planes) {
    ASSERT_TRUE(sp.label == SemanticClass::kWall || sp.label == SemanticClass::kFloor ||
                sp.label == SemanticClass::kCeiling);
    // Compare with the true plane of the matching label closest in angle.
    double best = 180.0, best_off = 1e9;
    for (const auto& rect : scene.rects) {
      const int want = sp.label == SemanticClass::kWall    ? testing::kNyuWall
                       : sp.label == SemanticClass::kFloor ? testing::kNyuFloor
                                                           : testing::kNyuCeiling;
      if (rect.label != want) continue;
      const Plane truth = rect.PlaneWorld().Transformed(pose.inverse()).OrientedToward({0, 0, 0});
      const double a = truth.AngleDeg(sp.plane_cam);
      if (a < best) best = a, best_off = std::abs(truth.d - sp.plane_cam.d);
    }
    EXPECT_LT(best, 2.0);
    EXPECT_LT(best_off, 0.03);
    EXPECT_GT(sp.normal_std_deg, 0.0);
    EXPECT_LT(sp.normal_std_deg, 2.0);
    EXPECT_GT(sp.offset_std_m, 0.0);
    floors += sp.label == SemanticClass::kFloor;
    walls += sp.label == SemanticClass::kWall;
  }
  EXPECT_GE(floors, 1);
  EXPECT_GE(walls, 1);
}

TEST(SemanticPlaneExtractor, EmptyLabelMapMeansNoSegmentation) {
  const auto cam = SmallCamera();
  const auto lf = RenderLabelled(KitchenScene(), cam, KitchenPose());
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  const auto res = ex.Extract(LabelMap{}, lf.frame.depth, cam);
  EXPECT_FALSE(res.has_segmentation);
  EXPECT_TRUE(res.planes.empty());
}

TEST(SemanticPlaneExtractor, UnknownClassIdIsAClearError) {
  const auto cam = SmallCamera();
  auto lf = RenderLabelled(KitchenScene(), cam, KitchenPose());
  lf.labels.labels.at(17, 9) = 41;  // NYU40 has ids 0..40
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  try {
    ex.Extract(lf.labels, lf.frame.depth, cam);
    FAIL() << "no error for id 41";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("41"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(17, 9)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("nyu40"), std::string::npos) << msg;
  }
}

TEST(SemanticPlaneExtractor, WrongSizeLabelMapIsAClearError) {
  const auto cam = SmallCamera();
  const auto lf = RenderLabelled(KitchenScene(), cam, KitchenPose());
  LabelMap small;
  small.labels = Image<uint16_t>(160, 120, 1, 1);
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  EXPECT_THROW(ex.Extract(small, lf.frame.depth, cam), std::invalid_argument);
}

/// Two walls meeting at a corner form one connected "wall" segment; RANSAC finds both planes.
/// With an instance map they are separate segments from the start and keep their instance id.
TEST(SemanticPlaneExtractor, CornerGivesTwoWallPlanesAndInstancesAreKept) {
  const auto scene = testing::BoxRoom(5.0, 4.0, 2.7);
  const auto cam = SmallCamera();
  const auto pose = testing::LookAt({2.5, 2.0, 1.5}, {5.0, 4.0, 1.5});  // corner x=5, y=4
  auto lf = RenderLabelled(scene, cam, pose);
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  auto count_walls = [](const SemanticPlanesResult& r) {
    int n = 0;
    for (const auto& p : r.planes) n += p.label == SemanticClass::kWall;
    return n;
  };
  const auto res = ex.Extract(lf.labels, lf.frame.depth, cam);
  EXPECT_EQ(count_walls(res), 2);
  lf.labels.instances = Image<uint16_t>(cam.width, cam.height, 1, 0);
  for (size_t i = 0; i < lf.rect_index.size(); ++i)
    lf.labels.instances.data[i] = static_cast<uint16_t>(lf.rect_index[i] + 1);
  const auto inst = ex.Extract(lf.labels, lf.frame.depth, cam);
  EXPECT_EQ(count_walls(inst), 2);
  for (const auto& p : inst.planes) EXPECT_GT(p.instance_id, 0);
}

TEST(SemanticPlaneExtractor, DeterministicForTheSameSeedSalt) {
  const auto cam = SmallCamera();
  const auto lf = RenderLabelled(KitchenScene(), cam, KitchenPose(), 0, 0.1);
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  const auto a = ex.Extract(lf.labels, lf.frame.depth, cam, 5);
  const auto b = ex.Extract(lf.labels, lf.frame.depth, cam, 5);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (size_t i = 0; i < a.planes.size(); ++i) {
    EXPECT_EQ(a.planes[i].plane_cam.normal, b.planes[i].plane_cam.normal);
    EXPECT_EQ(a.planes[i].plane_cam.d, b.planes[i].plane_cam.d);
  }
}

/// The same kitchen at 640 x 480 and at 1280 x 960 (same field of view): the angular sample
/// grid is the same, so the same labelled planes come back with the same support (planes match
/// by label, plane and centroid: the floor is two coplanar pieces around the table).
TEST(SemanticPlaneExtractor, SamePlanesAtTwiceTheResolution) {
  const auto scene = KitchenScene();
  const auto pose = KitchenPose();
  const PinholeCamera lo;  // 640 x 480, f = 525
  const PinholeCamera hi = lo.Scaled(1280, 960);
  const auto flo = RenderLabelled(scene, lo, pose);
  const auto fhi = RenderLabelled(scene, hi, pose);
  SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  const auto a = ex.Extract(flo.labels, flo.frame.depth, lo, 3);
  const auto b = ex.Extract(fhi.labels, fhi.frame.depth, hi, 3);
  ASSERT_GE(a.planes.size(), 3u);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (const auto& pa : a.planes) {
    int matches = 0;
    for (const auto& pb : b.planes) {
      if (pb.label != pa.label || pb.plane_cam.AngleDeg(pa.plane_cam) > 1.0 ||
          std::abs(pb.plane_cam.d - pa.plane_cam.d) > 0.02 ||
          (pb.centroid_cam - pa.centroid_cam).norm() > 0.1)
        continue;
      ++matches;
      EXPECT_NEAR(pb.segment_samples, pa.segment_samples, 0.05 * pa.segment_samples);
      EXPECT_NEAR(pb.inlier_samples, pa.inlier_samples, 0.05 * pa.inlier_samples);
    }
    EXPECT_EQ(matches, 1) << ToString(pa.label) << " plane d " << pa.plane_cam.d;
  }
}

}  // namespace
}  // namespace strux::semantics
