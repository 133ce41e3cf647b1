// GravityTracker on synthetic plane lists: floors, desks, walls and clutter seen from cameras
// with roll up to 45 deg and pitch up to 60 deg, with noise on the normals.
#include "strux/components/gravity.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "strux/geometry/random.hpp"

namespace strux::components {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kNoiseDeg = 1.5;     // normal noise of the synthetic planes
constexpr double kFrameTolDeg = 5.0;  // one frame's up from one or two noisy planes (3.3 sigma)

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// Room (z-up) directions. Plane normals point into the room, toward the camera.
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

/// Camera-to-room rotation: heading `yaw_deg` about up (0: looking along +x), pitched down by
/// `pitch_deg`, rolled by `roll_deg` about the optical axis (camera: x right, y down, z fwd).
Eigen::Matrix3d CameraRotation(double yaw_deg, double pitch_deg, double roll_deg) {
  Eigen::Matrix3d level;
  level.col(0) = -Eigen::Vector3d::UnitY();  // right
  level.col(1) = -Eigen::Vector3d::UnitZ();  // down
  level.col(2) = Eigen::Vector3d::UnitX();   // forward
  return Eigen::AngleAxisd(yaw_deg * kDeg, kUp) * level *
         Eigen::AngleAxisd(-pitch_deg * kDeg, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitZ());
}

/// A detected plane with room normal `n_room`, seen by a camera with camera-to-room rotation
/// `R`: camera-frame normal tilted by N(0, noise_deg) about a random axis, area `area_m2`.
DetectedPlane MakePlane(const Eigen::Vector3d& n_room, double area_m2, const Eigen::Matrix3d& R,
                        Rng& rng, double noise_deg = kNoiseDeg) {
  Eigen::Vector3d n = R.transpose() * n_room.normalized();
  Eigen::Vector3d axis(rng.Normal(), rng.Normal(), rng.Normal());
  axis = (axis - axis.dot(n) * n).normalized();
  n = Eigen::AngleAxisd(noise_deg * kDeg * rng.Normal(), axis) * n;
  DetectedPlane p;
  p.plane_cam = {n.normalized(), 1.5};
  p.centroid_cam = -1.5 * p.plane_cam.normal;
  p.extent_m = {1.5 * std::sqrt(area_m2), std::sqrt(area_m2) / 1.5};
  return p;
}

Eigen::Isometry3d Pose(const Eigen::Matrix3d& R_world_camera) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_world_camera;
  T.translation() = Eigen::Vector3d(0.5, -1.0, 1.4);
  return T;
}

/// A random unit vector.
Eigen::Vector3d RandomDirection(Rng& rng) {
  return Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
}

/// One frame of a hand-held posed sequence in a Manhattan room: random heading, roll in
/// [-45, 45] deg, pitch in [-10, 60] deg; a random subset of floor, desk, ceiling, the four
/// walls and an oblique clutter plane.
struct PosedFrame {
  Eigen::Matrix3d R_room_camera;
  std::vector<DetectedPlane> planes;
};
PosedFrame RandomPosedFrame(Rng& rng, bool with_horizontal) {
  PosedFrame f;
  f.R_room_camera = CameraRotation(rng.Uniform(0, 360), rng.Uniform(-10, 60), rng.Uniform(-45, 45));
  auto maybe = [&](double p, const Eigen::Vector3d& n, double area) {
    if (rng.Uniform() < p) f.planes.push_back(MakePlane(n, area, f.R_room_camera, rng));
  };
  if (with_horizontal) {
    maybe(0.6, kUp, 3.0);   // floor
    maybe(0.4, kUp, 0.7);   // desk
    maybe(0.2, -kUp, 3.0);  // ceiling
  }
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0),
                                   Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0)})
    maybe(0.5, n, rng.Uniform(1.5, 4.0));
  maybe(0.5, RandomDirection(rng), 0.5);  // clutter at any angle
  return f;
}

/// World frame of the poses: the room rotated, so that world up is not a coordinate axis.
Eigen::Matrix3d WorldFromRoom() {
  return Eigen::AngleAxisd(25 * kDeg, Eigen::Vector3d(1, 2, 0.5).normalized()).matrix();
}

/// Feeds `n` random posed frames; returns the last frame's estimate.
GravityEstimate RunPosedSequence(GravityTracker& g, Rng& rng, int n, bool with_horizontal,
                                 Eigen::Matrix3d* last_R_world_camera = nullptr) {
  const Eigen::Matrix3d W = WorldFromRoom();
  GravityEstimate est;
  for (int k = 0; k < n; ++k) {
    const PosedFrame f = RandomPosedFrame(rng, with_horizontal);
    const Eigen::Matrix3d R = W * f.R_room_camera;
    est = g.Update(f.planes, Pose(R));
    if (last_R_world_camera != nullptr) *last_R_world_camera = R;
  }
  return est;
}

TEST(GravityTracker, PosedSequenceConvergesAndOneOutlierFrameDoesNotMoveIt) {
  Rng rng(7);
  GravityTracker g;
  const Eigen::Vector3d up_world_true = WorldFromRoom() * kUp;
  // One frame is not enough evidence: the estimate does not exist yet.
  RunPosedSequence(g, rng, 1, true);
  EXPECT_FALSE(g.up_world().has_value());
  Eigen::Matrix3d R;
  const GravityEstimate last = RunPosedSequence(g, rng, 79, true, &R);
  ASSERT_TRUE(g.up_world().has_value());
  EXPECT_LT(AngleDeg(*g.up_world(), up_world_true), 1.0);
  EXPECT_EQ(last.source, GravitySource::kWorld);
  EXPECT_LT(AngleDeg(last.up_cam, R.transpose() * up_world_true), 1.0);

  // One outlier frame: two huge planes tilted 7 deg (inside the horizontal tolerance) and 20 deg
  // from horizontal, e.g. a ramp and a leaning board.
  const Eigen::Vector3d before = *g.up_world();
  const Eigen::Matrix3d Rc = CameraRotation(30, 40, 20);
  const Eigen::Vector3d tilted7 = Eigen::AngleAxisd(7 * kDeg, Eigen::Vector3d::UnitX()) * kUp;
  const Eigen::Vector3d tilted20 = Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitY()) * kUp;
  const std::vector<DetectedPlane> outlier{MakePlane(tilted7, 50.0, Rc, rng, 0.0),
                                           MakePlane(tilted20, 50.0, Rc, rng, 0.0)};
  const GravityEstimate est = g.Update(outlier, Pose(WorldFromRoom() * Rc));
  EXPECT_EQ(est.source, GravitySource::kWorld);
  EXPECT_LT(AngleDeg(*g.up_world(), before), 0.3);
  EXPECT_LT(AngleDeg(*g.up_world(), up_world_true), 1.0);
}

TEST(GravityTracker, PosedWallsAloneDefineUp) {
  Rng rng(11);
  GravityTracker g;
  RunPosedSequence(g, rng, 60, /*with_horizontal=*/false);
  ASSERT_TRUE(g.up_world().has_value());
  EXPECT_LT(AngleDeg(*g.up_world(), WorldFromRoom() * kUp), 1.0);
}

/// The walls a rolled camera sees: the one it faces and the side wall on the side it is rolled
/// toward (whose normal is then near camera -y, the trap of the per-frame prior).
struct Walls {
  Eigen::Vector3d front, side;
};
Walls VisibleWalls(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d fwd = R.col(2), minus_y = -R.col(1);
  Walls w{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX()};
  double most_facing = 1.0, most_misleading = -1.0;
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0),
                                   Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0)}) {
    if (n.dot(fwd) < most_facing) {
      most_facing = n.dot(fwd);
      w.front = n;
    }
    if (std::abs(n.dot(fwd)) < 0.5 && n.dot(minus_y) > most_misleading) {
      most_misleading = n.dot(minus_y);
      w.side = n;
    }
  }
  return w;
}

TEST(GravityTracker, UnposedTiltedSequenceKeepsUpThroughFramesWithoutFloor) {
  Rng rng(3);
  GravityTracker g;
  int no_floor_steep = 0, prior_misleading = 0, carried = 0, from_walls = 0;
  Eigen::Vector3d up_at_update = kUp;  // true camera-frame up when the estimate last changed
  for (int k = 0; k < 60; ++k) {
    // Roll 5 -> 45 deg and pitch 20 -> 60 deg over 28 frames, then wobbling near the maximum.
    const double ramp = std::min(k, 28) * 1.4;
    const double wobble = k > 28 ? 8.0 * std::abs(std::sin(0.2 * (k - 28))) : 0.0;
    const Eigen::Matrix3d R = CameraRotation(2.0 * k, 20 + ramp - wobble, 5 + ramp - wobble);
    const Eigen::Vector3d up_cam_true = R.transpose() * kUp;
    const Walls walls = VisibleWalls(R);
    std::vector<DetectedPlane> planes;
    if (k < 4) planes.push_back(MakePlane(kUp, 3.0, R, rng));  // the floor, first frames only
    if (k < 4 || k % 4 == 1) planes.push_back(MakePlane(kUp, 0.7, R, rng));  // desk
    if (k % 7 != 0) {
      planes.push_back(MakePlane(walls.front, 4.0, R, rng));
      if (k % 3 != 0) planes.push_back(MakePlane(walls.side, 3.0, R, rng));
    } else {  // nothing large but an oblique board
      planes.push_back(
          MakePlane(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitY()) * kUp, 1.0, R, rng));
    }
    planes.push_back(MakePlane(RandomDirection(rng), 0.1, R, rng));  // small clutter
    const GravityEstimate est = g.Update(planes, std::nullopt);
    // Noise; a carried up is also behind by the camera's turn since it was found.
    if (est.source != GravitySource::kCarried) up_at_update = up_cam_true;
    EXPECT_LT(AngleDeg(est.up_cam, up_cam_true), kFrameTolDeg + AngleDeg(up_at_update, up_cam_true))
        << "frame " << k;
    EXPECT_NE(est.source, GravitySource::kPrior) << "frame " << k;
    const double tilt = AngleDeg(up_cam_true, -Eigen::Vector3d::UnitY());
    if (k >= 4 && tilt > 55.0) ++no_floor_steep;
    if (k % 7 != 0 && k % 3 != 0 &&
        AngleDeg(R.transpose() * walls.side, -Eigen::Vector3d::UnitY()) < tilt)
      ++prior_misleading;
    carried += est.source == GravitySource::kCarried;
    from_walls += est.source == GravitySource::kWalls;
  }
  // The fixture is the hard case: steep tilts without a floor, and a side wall nearer camera -y
  // than up (which the per-frame prior would take for the floor).
  EXPECT_GE(no_floor_steep, 20);
  EXPECT_GE(prior_misleading, 10);
  EXPECT_GE(carried, 5);
  EXPECT_GE(from_walls, 10);
}

/// Desk frames: a desk and a monitor (vertical, 0.3 m^2), seen from `R`.
std::vector<DetectedPlane> DeskView(const Eigen::Matrix3d& R, Rng& rng) {
  return {MakePlane(kUp, 0.8, R, rng), MakePlane(-Eigen::Vector3d::UnitX(), 0.3, R, rng)};
}

TEST(GravityTracker, DeskSeenFromTiltedCameraIsNotMadeVertical) {
  Rng rng(5);
  GravityTracker g;
  for (int k = 0; k < 3; ++k) {  // a level-ish start: floor, desk, wall
    const Eigen::Matrix3d R = CameraRotation(0, 25, 0);
    std::vector<DetectedPlane> planes = DeskView(R, rng);
    planes.push_back(MakePlane(kUp, 3.0, R, rng));
    planes.push_back(MakePlane(-Eigen::Vector3d::UnitX(), 4.0, R, rng));
    g.Update(planes, std::nullopt);
  }
  Eigen::Matrix3d R;
  for (int k = 0; k <= 30; ++k) {  // tilting to roll 45, pitch 60: only the desk and the monitor
    R = CameraRotation(0, 25 + 35.0 * k / 30, 45.0 * k / 30);
    const GravityEstimate est = g.Update(DeskView(R, rng), std::nullopt);
    EXPECT_LT(AngleDeg(est.up_cam, R.transpose() * kUp), kFrameTolDeg) << "frame " << k;
    EXPECT_EQ(est.source, GravitySource::kFloor) << "frame " << k;
  }
  // The last view is the trap: the desk normal is far from camera -y.
  EXPECT_GT(AngleDeg(R.transpose() * kUp, -Eigen::Vector3d::UnitY()), 65.0);
  // Without a carried up the same view is ambiguous: the tracker says it does not know rather
  // than call the desk a wall.
  GravityTracker cold;
  EXPECT_EQ(cold.Update(DeskView(R, rng), std::nullopt).source, GravitySource::kPrior);
}

TEST(GravityTracker, PosesCarryUpBeforeTheWorldEstimateExists) {
  GravityConfig cfg;
  cfg.min_posed_frames = 1000;  // the world estimate never exists: only the carried up
  GravityTracker posed(cfg), unposed(cfg);
  Rng rng(9);
  const Eigen::Matrix3d W = WorldFromRoom();
  Eigen::Matrix3d R;
  GravityEstimate a, b;
  for (int k = 0; k < 23; ++k) {
    // Level-ish start with a floor and walls, then turning fast with nothing large in view.
    R = k < 3 ? CameraRotation(0, 20, 0) : CameraRotation(5.0 * k, 20 + 2.0 * (k - 2), 2.0 * k);
    std::vector<DetectedPlane> planes{MakePlane(RandomDirection(rng), 0.1, R, rng)};
    if (k < 3) {
      planes.push_back(MakePlane(kUp, 3.0, R, rng));
      planes.push_back(MakePlane(-Eigen::Vector3d::UnitX(), 4.0, R, rng));
      planes.push_back(MakePlane(Eigen::Vector3d::UnitY(), 3.0, R, rng));
    }
    a = posed.Update(planes, Pose(W * R));
    b = unposed.Update(planes, std::nullopt);
  }
  EXPECT_EQ(a.source, GravitySource::kCarried);
  EXPECT_LT(AngleDeg(a.up_cam, R.transpose() * kUp), kFrameTolDeg);
  EXPECT_GT(AngleDeg(b.up_cam, R.transpose() * kUp), 30.0);  // without poses it cannot know
}

TEST(GravityTracker, RepeatedEvidenceReplacesCarriedUpAfterATurnBeyondTheBound) {
  Rng rng(13);
  GravityTracker g;
  auto view = [&](const Eigen::Matrix3d& R) {
    return std::vector<DetectedPlane>{MakePlane(kUp, 3.0, R, rng),
                                      MakePlane(-Eigen::Vector3d::UnitX(), 4.0, R, rng),
                                      MakePlane(Eigen::Vector3d::UnitY(), 3.0, R, rng)};
  };
  for (int k = 0; k <= 9; ++k) g.Update(view(CameraRotation(0, 15, -3.0 * k)), std::nullopt);
  const Eigen::Matrix3d R = CameraRotation(0, 15, 25);  // 52 deg of roll in one step
  const Eigen::Vector3d up_true = R.transpose() * kUp;
  for (int k = 0; k < 2; ++k) {  // beyond the bound: kept until the new up repeats
    const GravityEstimate est = g.Update(view(R), std::nullopt);
    EXPECT_EQ(est.source, GravitySource::kCarried) << k;
    EXPECT_GT(AngleDeg(est.up_cam, up_true), 40.0) << k;
  }
  const GravityEstimate est = g.Update(view(R), std::nullopt);
  EXPECT_EQ(est.source, GravitySource::kFloor);
  EXPECT_LT(AngleDeg(est.up_cam, up_true), kFrameTolDeg);
}

/// Floor, the facing wall and a side wall seen from `R` (room frame).
std::vector<DetectedPlane> RoomView(const Eigen::Matrix3d& R, Rng& rng) {
  return {MakePlane(kUp, 3.0, R, rng), MakePlane(-Eigen::Vector3d::UnitX(), 4.0, R, rng),
          MakePlane(Eigen::Vector3d::UnitY(), 3.0, R, rng)};
}

TEST(GravityTracker, UnposedStartIsConfirmedWhileTheCameraTiltsBeyondTheInitLimit) {
  Rng rng(19);
  GravityTracker g;
  for (int k = 0; k < 12; ++k) {
    // Unambiguous only in the first frame (tilt 30 deg), then 6 deg more per frame.
    const Eigen::Matrix3d R = CameraRotation(0, 30 + 4.0 * k, 4.5 * k);
    const GravityEstimate est = g.Update(RoomView(R, rng), std::nullopt);
    EXPECT_NE(est.source, GravitySource::kPrior) << "frame " << k;
    EXPECT_LT(AngleDeg(est.up_cam, R.transpose() * kUp), kFrameTolDeg) << "frame " << k;
  }
  ASSERT_TRUE(g.carried_up_cam().has_value());
  // The same tilted view without the start is ambiguous.
  GravityTracker cold;
  EXPECT_EQ(cold.Update(RoomView(CameraRotation(0, 74, 49.5), rng), std::nullopt).source,
            GravitySource::kPrior);
}

TEST(GravityTracker, PosedWorldAxisFollowsTheCarriedUpWhenTheWalkStaysTilted) {
  // Three level-ish frames, then the camera stays pitched 60 deg down at the wall in front: the
  // mean camera up ends up ~55 deg from up but ~35 deg from that wall's axis. The world estimate
  // is formed late (as when the first views are ambiguous or small), after 30 frames.
  Rng rng(23);
  GravityConfig cfg;
  cfg.min_posed_frames = 30;
  GravityTracker g(cfg);
  const Eigen::Matrix3d W = WorldFromRoom();
  Eigen::Vector3d camera_up_sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 40; ++k) {
    const double pitch = k < 3 ? 20.0 : std::min(60.0, 20.0 + 10.0 * (k - 2));
    const Eigen::Matrix3d R = CameraRotation(2.0 * std::sin(0.3 * k), pitch, 3.0 * std::sin(k));
    camera_up_sum += R * -Eigen::Vector3d::UnitY();
    const GravityEstimate est = g.Update(RoomView(R, rng), Pose(W * R));
    EXPECT_LT(AngleDeg(est.up_cam, R.transpose() * kUp), kFrameTolDeg) << "frame " << k;
  }
  EXPECT_GT(AngleDeg(camera_up_sum, kUp), 50.0);
  EXPECT_LT(AngleDeg(camera_up_sum, Eigen::Vector3d::UnitX()), 40.0);
  ASSERT_TRUE(g.up_world().has_value());
  EXPECT_LT(AngleDeg(*g.up_world(), W * kUp), 1.0);
}

TEST(GravityTracker, ResetForgets) {
  Rng rng(17);
  GravityTracker g;
  Eigen::Matrix3d R;
  RunPosedSequence(g, rng, 40, true, &R);
  ASSERT_TRUE(g.up_world().has_value());
  ASSERT_TRUE(g.carried_up_cam().has_value());
  g.Reset();
  EXPECT_FALSE(g.up_world().has_value());
  EXPECT_FALSE(g.carried_up_cam().has_value());
  // A posed frame right after: no world estimate and nothing carried from before.
  const Eigen::Matrix3d Rt = CameraRotation(0, 60, 45);
  const GravityEstimate est = g.Update(DeskView(Rt, rng), Pose(WorldFromRoom() * Rt));
  EXPECT_EQ(est.source, GravitySource::kPrior);
  EXPECT_FALSE(g.up_world().has_value());
}

TEST(GravityConfig, ValidatesAndNamesTheField) {
  EXPECT_NO_THROW(GravityConfig{}.Validate());
  EXPECT_NO_THROW(GravityTracker{});
  auto expect_field = [](const char* field, auto mutate) {
    GravityConfig c;
    mutate(c);
    try {
      c.Validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    EXPECT_THROW(GravityTracker{c}, std::invalid_argument);
  };
  expect_field("max_gate_deg", [](GravityConfig& c) { c.max_gate_deg = 50; });
  expect_field("max_gate_deg", [](GravityConfig& c) { c.max_gate_deg = c.max_step_deg - 1; });
  expect_field("plane_tol_deg", [](GravityConfig& c) { c.plane_tol_deg = 0; });
  expect_field("confirm_frames", [](GravityConfig& c) { c.confirm_frames = 0; });
  expect_field("plausible_ratio", [](GravityConfig& c) { c.plausible_ratio = 1.5; });
  expect_field("cluster_angle_deg", [](GravityConfig& c) { c.cluster_angle_deg = 12; });
  expect_field("min_support_m2", [](GravityConfig& c) { c.min_support_m2 = -1; });
}

struct FieldNames {
  std::set<std::string> seen;
  int calls = 0;
  template <typename F>
  void operator()(const char* name, F&) {
    seen.insert(name);
    ++calls;
  }
};

TEST(GravityConfig, VisitsEveryFieldOnce) {
  FieldNames names;
  GravityConfig c;
  GravityConfig::VisitFields(c, names);
  EXPECT_EQ(names.calls, 19);
  EXPECT_EQ(names.seen.size(), 19u);
}

TEST(GravitySource, NamesRoundTrip) {
  std::set<std::string> names;
  for (const auto& [value, name] : EnumNames<GravitySource>::kTable) {
    EXPECT_EQ(ToString(value), name);
    EXPECT_EQ(FromString<GravitySource>(name), value);
    names.insert(name);
  }
  EXPECT_EQ(names.size(), 5u);
  EXPECT_THROW(FromString<GravitySource>("imu"), std::invalid_argument);
}

}  // namespace
}  // namespace strux::components
