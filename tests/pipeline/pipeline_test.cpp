#include "strux/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "strux/pipeline/keyframes.hpp"
#include "strux/pipeline/runtime.hpp"
#include "tests/semantics/labelled_scene.hpp"

namespace strux::pipeline {
namespace {

using semantics::ClassMap;
using semantics::SemanticClass;

PinholeCamera Cam() { return PinholeCamera{}.Scaled(320, 240); }

/// A pipeline config that labels a `none` frame from its own up estimate when the gravity
/// tracker has none (gravity.label_when_up_unknown): for tests of the validation of one view.
PipelineConfig UpFromThisFrame() {
  PipelineConfig c;
  c.gravity.label_when_up_unknown = true;
  return c;
}

/// Frames of the analytic kitchen along a short pan; labels rendered with 3% label noise.
std::vector<testing::LabelledFrame> KitchenSequence(int n) {
  std::vector<testing::LabelledFrame> seq;
  for (int i = 0; i < n; ++i) {
    seq.push_back(testing::RenderLabelled(testing::KitchenScene(), Cam(),
                                          testing::KitchenPose(0.15 * i, 0.8 + 0.05 * i),
                                          static_cast<size_t>(i), 0.03));
  }
  return seq;
}

/// A segmenter that looks its label map up by frame index (stands in for a network).
class TableSegmenter : public semantics::Segmenter {
 public:
  explicit TableSegmenter(const std::vector<testing::LabelledFrame>& seq) : seq_(seq) {}
  semantics::LabelMap Segment(const RgbdFrame& frame) override {
    return seq_.at(frame.index).labels;
  }
  std::string Name() const override { return "table"; }

 private:
  const std::vector<testing::LabelledFrame>& seq_;
};

class VectorSource : public FrameSource {
 public:
  explicit VectorSource(const std::vector<testing::LabelledFrame>& seq) : seq_(seq) {}
  std::optional<RgbdFrame> Next() override {
    if (next_ >= seq_.size()) return std::nullopt;
    return seq_[next_++].frame;
  }

 private:
  const std::vector<testing::LabelledFrame>& seq_;
  size_t next_ = 0;
};

class CollectSink : public ResultSink {
 public:
  void OnResult(const RgbdFrame&, const FrameResult& r) override { results.push_back(r); }
  std::vector<FrameResult> results;
};

/// Everything but the timings must be equal.
void ExpectSameResult(const FrameResult& a, const FrameResult& b) {
  ASSERT_EQ(a.frame_index, b.frame_index);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (size_t i = 0; i < a.planes.size(); ++i) {
    EXPECT_EQ(a.planes[i].plane_cam.normal, b.planes[i].plane_cam.normal);
    EXPECT_EQ(a.planes[i].plane_cam.d, b.planes[i].plane_cam.d);
    EXPECT_EQ(a.planes[i].inlier_pixels, b.planes[i].inlier_pixels);
  }
  ASSERT_EQ(a.semantic_planes.size(), b.semantic_planes.size());
  for (size_t i = 0; i < a.semantic_planes.size(); ++i) {
    EXPECT_EQ(a.semantic_planes[i].plane_cam.normal, b.semantic_planes[i].plane_cam.normal);
    EXPECT_EQ(a.semantic_planes[i].label, b.semantic_planes[i].label);
  }
  ASSERT_EQ(a.components.size(), b.components.size());
  for (size_t i = 0; i < a.components.size(); ++i) {
    EXPECT_EQ(a.components[i].plane_index, b.components[i].plane_index);
    EXPECT_EQ(a.components[i].label, b.components[i].label);
    EXPECT_EQ(a.components[i].score, b.components[i].score);
  }
  ASSERT_EQ(a.rejected.size(), b.rejected.size());
  for (size_t i = 0; i < a.rejected.size(); ++i) {
    EXPECT_EQ(a.rejected[i].plane_index, b.rejected[i].plane_index);
    EXPECT_EQ(a.rejected[i].reason, b.rejected[i].reason);
  }
  EXPECT_EQ(a.floor_height_m, b.floor_height_m);
  EXPECT_EQ(a.up_cam, b.up_cam);
}

TEST(Pipeline, KitchenGivesWallsAndFloorButNoFurniture) {
  const auto seq = KitchenSequence(1);
  Pipeline p(PipelineConfig{}, ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
  const FrameResult r = p.ProcessFrame(seq[0].frame, seq[0].labels);
  ASSERT_FALSE(r.planes.empty());
  EXPECT_EQ(r.up_source, components::UpSource::kGiven);
  int floors = 0, walls = 0;
  for (const auto& c : r.components) {
    const int label =
        testing::KitchenScene()
            .rects[static_cast<size_t>(testing::RectOf(seq[0], r.planes[c.plane_index]))]
            .label;
    if (c.label == SemanticClass::kFloor) {
      EXPECT_EQ(label, testing::kNyuFloor);
      ++floors;
      ASSERT_TRUE(c.plane_world.has_value());
      EXPECT_NEAR(c.plane_world->normal.z(), 1.0, 0.01);
      EXPECT_NEAR(c.plane_world->d, 0.0, 0.03);  // floor at z = 0
    } else {
      EXPECT_EQ(c.label, SemanticClass::kWall);
      EXPECT_EQ(label, testing::kNyuWall);
      ++walls;
    }
  }
  EXPECT_EQ(floors, 1);
  EXPECT_GE(walls, 1);
  size_t accounted = r.rejected.size();
  for (const auto& c : r.components) accounted += c.plane_indices.size();
  EXPECT_EQ(accounted, r.planes.size());  // every plane is a component or has a reason
}

/// A 2 m cupboard that the segmentation calls wall (every face labelled wall). Seen from across
/// the room its top edge has the wall behind it above: wall_free_top. Seen close up, looking
/// down, its top is out of view; the free-top memory still rejects it (wall_free_top_seen),
/// and without the memory it would pass as a wall.
TEST(Pipeline, FreeTopMemoryRejectsCupboardFrontWhoseTopLeftTheView) {
  testing::Scene scene = testing::BoxRoom(5.0, 4.0, 2.7);
  testing::AddBox(scene, {4.4, 0.8, 0.0}, {5.0, 2.4, 2.0}, testing::kNyuWall);
  auto is_front = [](const components::Component& c, const Eigen::Isometry3d& T) {
    const Plane w = c.plane_cam.Transformed(T);
    return std::abs(w.normal.x()) > 0.98 && std::abs(std::abs(w.d) - 4.4) < 0.08;
  };
  const std::vector<Eigen::Isometry3d> poses = {
      testing::LookAt({1.0, 1.6, 1.5}, {4.4, 1.6, 1.6}),
      testing::LookAt({1.2, 1.5, 1.5}, {4.4, 1.6, 1.6}),
      testing::LookAt({3.7, 1.6, 1.5}, {4.4, 1.6, 0.9}),
  };
  std::vector<testing::LabelledFrame> seq;
  for (size_t i = 0; i < poses.size(); ++i)
    seq.push_back(testing::RenderLabelled(scene, Cam(), poses[i], i));
  for (const bool memory : {true, false}) {
    PipelineConfig cfg;
    cfg.free_top_memory.enabled = memory;
    Pipeline p(cfg, ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
    std::vector<FrameResult> results;
    for (const auto& lf : seq) results.push_back(p.ProcessFrame(lf.frame, lf.labels));
    auto count_reason = [](const FrameResult& r, components::RejectReason reason) {
      return std::count_if(r.rejected.begin(), r.rejected.end(),
                           [&](const components::RejectedPlane& x) { return x.reason == reason; });
    };
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_GE(count_reason(results[i], components::RejectReason::kWallFreeTop), 1) << i;
      for (const auto& c : results[i].components) EXPECT_FALSE(is_front(c, poses[i])) << i;
    }
    const FrameResult& close = results[2];
    const bool front_kept = std::any_of(close.components.begin(), close.components.end(),
                                        [&](const auto& c) { return is_front(c, poses[2]); });
    EXPECT_EQ(front_kept, !memory) << "memory " << memory;
    EXPECT_EQ(count_reason(close, components::RejectReason::kWallFreeTopSeen) >= 1, memory);
  }
}

/// Without segmentation (the `none` ablation) the table top is still no floor (it is a step
/// above the floor, and 0.75 m below a camera at 1.5 m: under its height prior). Up from this
/// frame alone (the tracker finds the view ambiguous: GeometryOnlyLabelsNothingWithoutUp).
TEST(Pipeline, GeometryOnlyRejectsTableTop) {
  const auto seq = KitchenSequence(1);
  Pipeline p(UpFromThisFrame(), ClassMap::Preset("nyu40"));
  const FrameResult r = p.ProcessFrame(seq[0].frame, semantics::LabelMap{});
  EXPECT_FALSE(r.has_segmentation);
  EXPECT_EQ(r.up_source, components::UpSource::kFloor);
  int floors = 0;
  bool table_rejected = false;
  for (const auto& c : r.components) {
    if (c.label != SemanticClass::kFloor) continue;
    ++floors;
    EXPECT_EQ(testing::KitchenScene()
                  .rects[static_cast<size_t>(testing::RectOf(seq[0], r.planes[c.plane_index]))]
                  .label,
              testing::kNyuFloor);
  }
  // Above the floor, or (first) too close below the camera for its height prior.
  for (const auto& rj : r.rejected)
    table_rejected |= rj.reason == components::RejectReason::kAboveFloor ||
                      rj.reason == components::RejectReason::kFloorNotBelowCamera;
  EXPECT_EQ(floors, 1);
  EXPECT_TRUE(table_rejected);
}

/// The kitchen with `--segmenter none`: the cupboard front (a counter-like top at 0.9 m on it,
/// in front of the wall) is rejected with a reason, and the wall behind it is kept.
TEST(Pipeline, GeometryOnlyRejectsTheCupboardFrontKeepsTheWall) {
  const auto seq = KitchenSequence(1);
  Pipeline p(UpFromThisFrame(), ClassMap::Preset("nyu40"));
  const FrameResult r = p.ProcessFrame(seq[0].frame, semantics::LabelMap{});
  const auto scene = testing::KitchenScene();
  auto label_of = [&](int plane) {
    return scene.rects[static_cast<size_t>(testing::RectOf(seq[0], r.planes[plane]))].label;
  };
  bool wall_kept = false;
  for (const auto& c : r.components) {
    if (c.label != SemanticClass::kWall) continue;
    for (const int pi : c.plane_indices) EXPECT_NE(label_of(pi), testing::kNyuCabinet);
    wall_kept |= label_of(c.plane_index) == testing::kNyuWall;
  }
  EXPECT_TRUE(wall_kept);
  bool front_rejected = false;
  for (const auto& rj : r.rejected) {
    if (rj.label != SemanticClass::kWall || label_of(rj.plane_index) != testing::kNyuCabinet)
      continue;
    front_rejected |= rj.reason == components::RejectReason::kWallFurnitureTop ||
                      rj.reason == components::RejectReason::kWallFreeTop;
  }
  EXPECT_TRUE(front_rejected);
}

/// By default (gravity.label_when_up_unknown off), a `none` frame without any known up and
/// with a view the gravity tracker finds ambiguous labels nothing: every plane is rejected as
/// up_unknown. This kitchen view is such a view although the camera is pitched only 13 deg: the
/// big wall and the cupboard front outweigh the floor, and an axis tilted by 30 deg about the
/// wall's normal keeps them vertical. The option labels it from the per-frame estimate.
TEST(Pipeline, GeometryOnlyLabelsNothingWithoutUp) {
  const auto seq = KitchenSequence(1);
  RgbdFrame f = seq[0].frame;
  f.T_world_camera.reset();
  const PipelineConfig cfg;
  ASSERT_FALSE(cfg.gravity.label_when_up_unknown);
  Pipeline p(cfg, ClassMap::Preset("nyu40"));
  const FrameResult r = p.ProcessFrame(f, semantics::LabelMap{});
  ASSERT_FALSE(r.planes.empty());
  ASSERT_EQ(r.up_source, components::UpSource::kPrior);
  EXPECT_TRUE(r.components.empty());
  ASSERT_EQ(r.rejected.size(), r.planes.size());
  for (const auto& rj : r.rejected) EXPECT_EQ(rj.reason, components::RejectReason::kUpUnknown);
  Pipeline q(UpFromThisFrame(), ClassMap::Preset("nyu40"));
  EXPECT_FALSE(q.ProcessFrame(f, semantics::LabelMap{}).components.empty());
}

TEST(Runtime, ThreadedSpinEqualsSynchronousSteps) {
  const auto seq = KitchenSequence(6);
  PipelineConfig cfg;
  std::vector<FrameResult> sync_results;
  {
    Pipeline p(cfg, ClassMap::Preset("nyu40"));
    TableSegmenter seg(seq);
    CollectSink sink;
    Runtime rt(p, &seg, {&sink});
    VectorSource src(seq);
    while (rt.SpinOnce(src)) {
    }
    sync_results = sink.results;
  }
  Pipeline p(cfg, ClassMap::Preset("nyu40"));
  TableSegmenter seg(seq);
  CollectSink sink;
  Runtime rt(p, &seg, {&sink}, RuntimeConfig{2});
  VectorSource src(seq);
  EXPECT_EQ(rt.Spin(src), seq.size());
  ASSERT_EQ(sink.results.size(), sync_results.size());
  ASSERT_EQ(sync_results.size(), seq.size());
  size_t components = 0;
  for (size_t i = 0; i < seq.size(); ++i) {
    EXPECT_EQ(sink.results[i].frame_index, i);  // in order
    ExpectSameResult(sink.results[i], sync_results[i]);
    components += sink.results[i].components.size();
  }
  EXPECT_GT(components, seq.size());  // non-trivial output
}

class ThrowingSegmenter : public semantics::Segmenter {
 public:
  semantics::LabelMap Segment(const RgbdFrame& f) override {
    if (f.index == 2) throw std::runtime_error("segmenter failed on frame 2");
    return {};
  }
  std::string Name() const override { return "throwing"; }
};

TEST(Runtime, SpinRethrowsStageErrors) {
  const auto seq = KitchenSequence(4);
  Pipeline p(PipelineConfig{}, ClassMap::Preset("nyu40"));
  ThrowingSegmenter seg;
  CollectSink sink;
  Runtime rt(p, &seg, {&sink});
  VectorSource src(seq);
  EXPECT_THROW(rt.Spin(src), std::runtime_error);
  EXPECT_LE(sink.results.size(), 2u);
}

TEST(KeyframeSelector, EveryNAndMotion) {
  KeyframeConfig c;
  c.mode = KeyframeMode::kEveryN;
  c.every_n = 3;
  KeyframeSelector every(c);
  std::vector<int> picked;
  RgbdFrame f;
  for (int i = 0; i < 7; ++i) {
    f.index = static_cast<size_t>(i);
    if (every.Update(f)) picked.push_back(i);
  }
  EXPECT_EQ(picked, (std::vector<int>{0, 3, 6}));

  c.mode = KeyframeMode::kMotion;
  c.min_translation_m = 0.10;
  c.min_rotation_deg = 10.0;
  KeyframeSelector motion(c);
  picked.clear();
  for (int i = 0; i < 8; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 0.04 * i;  // 4 cm per frame: a keyframe every 3rd frame
    if (i == 7) T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).matrix();
    f.index = static_cast<size_t>(i);
    f.T_world_camera = T;
    if (motion.Update(f)) picked.push_back(i);
  }
  EXPECT_EQ(picked, (std::vector<int>{0, 3, 6, 7}));
}

TEST(KeyframeMode, NamesRoundTrip) {
  for (const auto& [value, name] : EnumNames<KeyframeMode>::kTable)
    EXPECT_EQ(FromString<KeyframeMode>(name), value);
}

TEST(Runtime, KeyframeOnlyModeSkipsFrames) {
  const auto seq = KitchenSequence(5);
  PipelineConfig cfg;
  cfg.keyframes.mode = KeyframeMode::kEveryN;
  cfg.keyframes.every_n = 2;
  Pipeline p(cfg, ClassMap::Preset("nyu40"));
  CollectSink sink;
  Runtime rt(p, nullptr, {&sink});
  VectorSource src(seq);
  EXPECT_EQ(rt.Spin(src), 3u);
  ASSERT_EQ(sink.results.size(), 3u);
  EXPECT_EQ(sink.results[1].frame_index, 2u);
}

// The shared sensor section is validated with the pipeline; the message names the bad field
// with its path.
TEST(SensorConfig, ValidateNamesEachBadField) {
  auto message = [](auto mutate) -> std::string {
    PipelineConfig c;
    mutate(c.sensor);
    try {
      c.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message([](SensorConfig&) {}), "");
  const std::vector<std::pair<std::string, std::function<void(SensorConfig&)>>> bad = {
      {"sensor.depth_noise.sigma0_m", [](SensorConfig& s) { s.depth_noise.sigma0_m = 0.0; }},
      {"sensor.depth_noise.quadratic_per_m",
       [](SensorConfig& s) { s.depth_noise.quadratic_per_m = -1e-3; }},
      {"sensor.depth_noise.z0_m", [](SensorConfig& s) { s.depth_noise.z0_m = NAN; }},
      {"sensor.min_depth_m", [](SensorConfig& s) { s.min_depth_m = -0.1; }},
      {"sensor.max_depth_m", [](SensorConfig& s) { s.max_depth_m = s.min_depth_m; }},
      {"sensor.max_depth_m", [](SensorConfig& s) { s.max_depth_m = INFINITY; }},
  };
  for (const auto& [field, mutate] : bad) {
    const std::string what = message(mutate);
    EXPECT_EQ(what.rfind(field + ":", 0), 0u) << field << " -> '" << what << "'";
  }
  // The pipeline refuses it too.
  PipelineConfig c;
  c.sensor.max_depth_m = 0.0;
  EXPECT_THROW(Pipeline(c, ClassMap::Preset("nyu40")), std::invalid_argument);
}

// Every stage reads the one sensor section: a range that ends before the kitchen's nearest
// surface leaves the detector and the semantic planes empty-handed; the default range does not.
TEST(Pipeline, EveryStageReadsTheSharedSensorRange) {
  const auto seq = KitchenSequence(1);
  Pipeline full(PipelineConfig{}, ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
  const FrameResult all = full.ProcessFrame(seq[0].frame, seq[0].labels);
  EXPECT_FALSE(all.planes.empty());
  EXPECT_FALSE(all.semantic_planes.empty());
  EXPECT_FALSE(all.components.empty());
  PipelineConfig near;
  near.sensor.max_depth_m = 0.35;
  Pipeline p(near, ClassMap::Preset("nyu40"), Eigen::Vector3d(0, 0, -1));
  const FrameResult r = p.ProcessFrame(seq[0].frame, seq[0].labels);
  EXPECT_TRUE(r.planes.empty());
  EXPECT_TRUE(r.semantic_planes.empty());
  EXPECT_TRUE(r.components.empty());
}

TEST(PipelineConfig, ValidatesNestedConfigs) {
  PipelineConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.fusion.min_score = -1.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  EXPECT_THROW(Pipeline(c, ClassMap::Preset("nyu40")), std::invalid_argument);
  EXPECT_THROW(Pipeline(PipelineConfig{}, ClassMap::Preset("nyu40"), Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

/// Camera-to-world pose in the kitchen (world z up): heading `yaw_deg` about z (0: looking along
/// +x), pitched down by `pitch_deg`, rolled by `roll_deg` about the optical axis.
Eigen::Isometry3d TiltedPose(const Eigen::Vector3d& eye, double yaw_deg, double pitch_deg,
                             double roll_deg) {
  constexpr double kDeg = M_PI / 180.0;
  Eigen::Matrix3d level;
  level.col(0) = -Eigen::Vector3d::UnitY();  // camera x: right
  level.col(1) = -Eigen::Vector3d::UnitZ();  // camera y: down
  level.col(2) = Eigen::Vector3d::UnitX();   // camera z: forward
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) * level *
               Eigen::AngleAxisd(-pitch_deg * kDeg, Eigen::Vector3d::UnitX()) *
               Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitZ());
  T.translation() = eye;
  return T;
}

/// The true poses of a hand-held camera walking up to the kitchen table: three level-ish views of
/// the floor, the table and the walls, then tilting to roll 45 deg and pitch 60 deg down over the
/// table top.
std::vector<Eigen::Isometry3d> TiltedTablePoses() {
  constexpr int kFrames = 14;
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < kFrames; ++i) {
    const double t = std::max(0, i - 2) / static_cast<double>(kFrames - 3);
    const Eigen::Vector3d eye = Eigen::Vector3d(0.8, 1.9, 1.5) + t * Eigen::Vector3d(1.1, 0, 0);
    poses.push_back(TiltedPose(eye, 5.0, 20.0 + 40.0 * t, 45.0 * t));
  }
  return poses;
}

/// Without gravity the up of a strongly tilted camera comes from the sequence (the gravity
/// tracker), so the `none` ablation keeps the table top horizontal: it never becomes a wall, and
/// no wall becomes a floor. Posed (the world estimate) and unposed (the carried up). The last
/// view alone is the trap: from it, the per-frame estimate makes the table top a wall.
TEST(Pipeline, TiltedCameraWithoutGravityKeepsTheTableTopHorizontal) {
  const testing::Scene scene = testing::KitchenScene();
  const auto poses = TiltedTablePoses();
  auto is_table = [&](const testing::LabelledFrame& lf, const DetectedPlane& plane) {
    return scene.rects[static_cast<size_t>(testing::RectOf(lf, plane))].label == testing::kNyuTable;
  };
  for (const bool posed : {true, false}) {
    Pipeline p(PipelineConfig{}, ClassMap::Preset("nyu40"));
    int table_tops_seen = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      const auto lf = testing::RenderLabelled(scene, Cam(), poses[i], i, 0.0, posed);
      const FrameResult r = p.ProcessFrame(lf.frame, semantics::LabelMap{});
      const Eigen::Matrix3d R = poses[i].linear();
      const Eigen::Vector3d up_true = R.transpose() * Eigen::Vector3d::UnitZ();
      EXPECT_LT(components::AngleBetweenDeg(r.up_cam, up_true), 3.0) << posed << " frame " << i;
      EXPECT_NE(r.up_source, components::UpSource::kPrior) << posed << " frame " << i;
      for (const auto& pl : r.planes)
        table_tops_seen += is_table(lf, pl) && (R * pl.plane_cam.normal).z() > 0.95 &&
                           pl.inlier_pixels.size() > 5000;
      for (const auto& c : r.components) {
        const double vertical = std::abs((R * c.plane_cam.normal).z());  // 1: horizontal plane
        if (c.label == SemanticClass::kWall) {
          EXPECT_LT(vertical, 0.5) << posed << " frame " << i;
          EXPECT_FALSE(is_table(lf, r.planes[c.plane_index])) << posed << " frame " << i;
        } else {
          EXPECT_GT(vertical, 0.9) << posed << " frame " << i;
        }
      }
    }
    EXPECT_GE(table_tops_seen, 10) << posed;  // the desk is in view, large, all along
    EXPECT_EQ(
        p.ProcessFrame(testing::RenderLabelled(scene, Cam(), poses.back(), 99, 0.0, posed).frame,
                       semantics::LabelMap{})
            .up_source,
        posed ? components::UpSource::kWorld : components::UpSource::kFloor);
    // Reset forgets the sequence's up: the last view alone is ambiguous again.
    p.Reset();
    const FrameResult after_reset =
        p.ProcessFrame(testing::RenderLabelled(scene, Cam(), poses.back(), 0, 0.0, posed).frame,
                       semantics::LabelMap{});
    EXPECT_GT(components::AngleBetweenDeg(
                  after_reset.up_cam, poses.back().linear().transpose() * Eigen::Vector3d::UnitZ()),
              45.0)
        << posed;
  }
  // The trap: the last view without the sequence (the tracker has no evidence, this view only).
  Pipeline cold(PipelineConfig{}, ClassMap::Preset("nyu40"));
  const auto last = testing::RenderLabelled(scene, Cam(), poses.back(), 0);
  EXPECT_GT(
      components::AngleBetweenDeg(poses.back().linear().transpose() * Eigen::Vector3d::UnitZ(),
                                  -Eigen::Vector3d::UnitY()),
      65.0);
  const FrameResult r = cold.ProcessFrame(last.frame, semantics::LabelMap{});
  const bool table_as_wall =
      std::any_of(r.components.begin(), r.components.end(), [&](const components::Component& c) {
        return c.label == SemanticClass::kWall && is_table(last, r.planes[c.plane_index]);
      });
  EXPECT_TRUE(table_as_wall);
}

TEST(PipelineConfig, ValidatesTheGravitySection) {
  PipelineConfig c;
  c.gravity.max_gate_deg = 50.0;  // beyond 45 deg a wall's normal is as near as the desk's
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  EXPECT_THROW(Pipeline(c, ClassMap::Preset("nyu40")), std::invalid_argument);
}

}  // namespace
}  // namespace strux::pipeline
