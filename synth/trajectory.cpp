#include "synth/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "synth/random.hpp"

namespace strux::synth {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDeg = M_PI / 180.0;

struct Door {
  Vector2d center, normal;  // normal points from room_a to room_b
  int room_a, room_b;
};

std::vector<Door> FindDoors(const SceneModel& scene) {
  std::vector<Door> doors;
  for (const auto& w : scene.description.walls) {
    if (w.is_arc) continue;
    const Vector2d t = (w.to - w.from).normalized();
    const Vector2d n(-t.y(), t.x());
    for (const auto& op : w.openings) {
      if (op.type != "door") continue;
      const Vector2d c = w.from + (op.offset_m + 0.5 * op.width_m) * t;
      const int ra = scene.RoomAt(c - 0.6 * n), rb = scene.RoomAt(c + 0.6 * n);
      if (ra >= 0 && rb >= 0 && ra != rb) doors.push_back({c, n, ra, rb});
    }
  }
  return doors;
}

/// Free 2D distance from `p` along `dir` to the nearest wall rectangle spanning height z.
double FreeDistance(const SceneModel& scene, const Vector2d& p, const Vector2d& dir, double z) {
  double best = 20.0;
  for (const auto& o : scene.obstacles) {
    if (o.is_box || z < o.z0 || z > o.z1) continue;
    const Vector2d e = o.b - o.a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Vector2d ap = o.a - p;
    const double t = (ap.x() * e.y() - ap.y() * e.x()) / den;
    const double s = (ap.x() * dir.y() - ap.y() * dir.x()) / den;
    if (t > 0 && s >= 0 && s <= 1) best = std::min(best, t);
  }
  return best;
}

std::string Pt(const Vector2d& p) {
  std::ostringstream os;
  os.precision(3);
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

/// Centripetal Catmull-Rom through `pts`, densely sampled (~2 cm).
std::vector<Vector2d> Spline(const std::vector<Vector2d>& pts) {
  std::vector<Vector2d> out;
  if (pts.size() < 2) return pts;
  auto at = [&](int i) {
    if (i < 0) return Vector2d(2 * pts[0] - pts[1]);
    if (i >= static_cast<int>(pts.size())) {
      const size_t n = pts.size();
      return Vector2d(2 * pts[n - 1] - pts[n - 2]);
    }
    return pts[static_cast<size_t>(i)];
  };
  for (int i = 0; i + 1 < static_cast<int>(pts.size()); ++i) {
    const Vector2d p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    auto knot = [](const Vector2d& a, const Vector2d& b) {
      return std::sqrt(std::max((b - a).norm(), 1e-6));
    };
    const double t0 = 0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
    const int steps = std::max(2, static_cast<int>((p2 - p1).norm() / 0.02));
    for (int k = 0; k < steps; ++k) {
      const double t = t1 + (t2 - t1) * k / steps;
      const Vector2d a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
      const Vector2d a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
      const Vector2d a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
      const Vector2d b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
      const Vector2d b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
      out.push_back((t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2);
    }
  }
  out.push_back(pts.back());
  return out;
}

std::vector<Vector2d> Densify(const std::vector<Vector2d>& pts, double max_step) {
  std::vector<Vector2d> out;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((pts[i + 1] - pts[i]).norm() / max_step)));
    for (int k = 0; k < n; ++k) out.push_back(pts[i] + (pts[i + 1] - pts[i]) * (double(k) / n));
  }
  if (!pts.empty()) out.push_back(pts.back());
  return out;
}

/// A random point in room `r` with `margin` clearance, or nullopt-like (false).
bool SampleFree(const SceneModel& scene, int r, double margin, double z, Rng& rng, Vector2d* out) {
  const auto& poly = scene.description.rooms[static_cast<size_t>(r)].floor;
  Eigen::AlignedBox2d box;
  for (const auto& p : poly) box.extend(p);
  for (int k = 0; k < 300; ++k) {
    const Vector2d p(rng.Uniform(box.min().x(), box.max().x()),
                     rng.Uniform(box.min().y(), box.max().y()));
    if (!PointInPolygon(poly, p) || BoundaryDistance(poly, p) < margin) continue;
    if (scene.Clearance(Vector3d(p.x(), p.y(), z)) < margin) continue;
    *out = p;
    return true;
  }
  return false;
}

/// Waypoints of one random tour through the rooms connected by doors, starting in room 0.
std::vector<Vector2d> RoomTour(const SceneModel& scene, const std::vector<Door>& doors,
                               double margin, double z, Rng& rng, int start_room) {
  std::vector<Vector2d> pts;
  std::vector<bool> seen(scene.description.rooms.size(), false);
  auto add_points = [&](int r, int n) {
    for (int k = 0; k < n; ++k) {
      Vector2d p;
      if (SampleFree(scene, r, margin, z, rng, &p)) pts.push_back(p);
    }
  };
  // Iterative DFS keeps the path physically continuous through doors.
  struct Frame {
    int room;
    size_t next_door;
  };
  std::vector<Frame> stack{{start_room, 0}};
  seen[static_cast<size_t>(start_room)] = true;
  add_points(start_room, 2);
  while (!stack.empty()) {
    Frame& f = stack.back();
    bool moved = false;
    for (; f.next_door < doors.size(); ++f.next_door) {
      const Door& d = doors[f.next_door];
      int other = -1;
      double sgn = 1.0;
      if (d.room_a == f.room) other = d.room_b;
      if (d.room_b == f.room) {
        other = d.room_a;
        sgn = -1.0;
      }
      if (other < 0 || seen[static_cast<size_t>(other)]) continue;
      seen[static_cast<size_t>(other)] = true;
      pts.push_back(d.center - sgn * 0.7 * d.normal);
      pts.push_back(d.center);
      pts.push_back(d.center + sgn * 0.7 * d.normal);
      add_points(other, 2);
      ++f.next_door;
      stack.push_back({other, 0});
      moved = true;
      break;
    }
    if (moved) continue;
    // Walk back through the door we came in by.
    const int room = f.room;
    stack.pop_back();
    if (stack.empty()) break;
    const int parent = stack.back().room;
    for (const Door& d : doors) {
      if ((d.room_a == parent && d.room_b == room) || (d.room_b == parent && d.room_a == room)) {
        const double sgn = d.room_b == room ? 1.0 : -1.0;  // normal points parent -> room
        pts.push_back(d.center + sgn * 0.7 * d.normal);
        pts.push_back(d.center);
        pts.push_back(d.center - sgn * 0.7 * d.normal);
        add_points(parent, 1);
        break;
      }
    }
  }
  return pts;
}

/// Length of the polyline `p`, metres.
double PolylineLength(const std::vector<Vector2d>& p) {
  double l = 0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

/// The description's waypoints as a route: with `laps` > 0 exactly that many rounds (the closed
/// loop, or out and back along an open path), ending at the first waypoint; else repeated
/// (loop) or walked back and forth (open path) until at least `needed_m` metres long.
std::vector<Vector2d> WaypointRoute(const SceneDescription& desc, double needed_m, int laps) {
  std::vector<Vector2d> base = desc.waypoints;
  if (desc.waypoints_loop) base.push_back(base.front());
  std::vector<Vector2d> pts = base;
  if (laps > 0) {
    if (!desc.waypoints_loop) pts.insert(pts.end(), base.rbegin() + 1, base.rend());
    const std::vector<Vector2d> lap = pts;
    for (int k = 1; k < laps; ++k) pts.insert(pts.end(), lap.begin() + 1, lap.end());
  } else {
    double len = PolylineLength(pts);
    bool forward = false;
    while (len < needed_m && base.size() > 1) {
      if (desc.waypoints_loop) {
        pts.insert(pts.end(), base.begin() + 1, base.end());
      } else {
        if (forward) {
          pts.insert(pts.end(), base.begin() + 1, base.end());
        } else {
          pts.insert(pts.end(), base.rbegin() + 1, base.rend());
        }
        forward = !forward;
      }
      len = PolylineLength(pts);
    }
  }
  if (pts.size() == 1) pts.push_back(pts[0] + Vector2d(0.3, 0));
  return pts;
}

/// Random door tours from room 0 (RoomTour): with `laps` > 0 that many tours and a return to
/// the first point, else tours until at least `needed_m` metres. Fewer than two points when no
/// room has free points.
std::vector<Vector2d> TourRoute(const SceneModel& scene, const std::vector<Door>& doors,
                                double margin, double z, Rng& rng, double needed_m, int laps) {
  std::vector<Vector2d> pts;
  double len = 0;
  for (int k = 0; laps > 0 ? k < laps : len < needed_m; ++k) {
    auto tour = RoomTour(scene, doors, margin, z, rng, 0);
    if (tour.size() < 2) break;
    for (const auto& p : tour) {
      if (!pts.empty()) len += (p - pts.back()).norm();
      pts.push_back(p);
    }
  }
  if (laps > 0 && pts.size() >= 2) pts.push_back(pts.front());
  return pts;
}

/// The walking speed (m/s) for which cfg.frames frames with the walk's +-30 % speed variation
/// (phase `phase0`) cover exactly `route_m` metres.
double FittedSpeed(double route_m, const TrajectoryConfig& cfg, double phase0) {
  const double dt = 1.0 / cfg.rate_hz;
  double steps = 0.0;  // sum of dt * (speed factor) over the cfg.frames - 1 steps
  for (int i = 0; i + 1 < cfg.frames; ++i) {
    const double t = i * dt;
    steps += dt * (1.0 + 0.3 * std::sin(2 * M_PI * t / 9.0 + phase0));
  }
  return steps > 0.0 ? route_m / steps : cfg.speed_mps;
}

/// Low-pass filter (three box passes ~ Gaussian) of a sequence.
std::vector<double> Smooth(const std::vector<double>& x, int radius) {
  std::vector<double> a = x, b(x.size());
  const int n = static_cast<int>(x.size());
  for (int pass = 0; pass < 3; ++pass) {
    for (int i = 0; i < n; ++i) {
      double s = 0;
      int c = 0;
      for (int k = std::max(0, i - radius); k <= std::min(n - 1, i + radius); ++k, ++c) s += a[k];
      b[i] = s / c;
    }
    a.swap(b);
  }
  return a;
}

/// Smooth signal in [-1, 1] reaching +-1 once per `period_s` seconds: the sine of a phase that
/// advances at a rate varying by +-26 % (so the sweep is not a pure sine).
double Sweep(double t, double period_s, double phase0, double phase1) {
  return std::sin(2 * M_PI * t / period_s + phase0 +
                  0.6 * std::sin(2 * M_PI * t / (2.3 * period_s) + phase1));
}

/// Camera pitch and roll, radians.
struct Tilt {
  double pitch, roll;
};

/// The strongly tilted hand-held camera of cfg.max_pitch_deg / cfg.max_roll_deg at time `t`
/// (seconds): each angle with a maximum > 0 becomes (max - s) Sweep + s shake with
/// s = min(shake amplitude `shake_rad`, max), so |angle| <= max; an angle whose maximum is 0
/// keeps its value in `base`. `ph` holds the sweep phases, `shake_*` the shake in [-1, 1].
Tilt HandHeldTilt(const TrajectoryConfig& cfg, const std::array<double, 4>& ph, double t, Tilt base,
                  double shake_rad, double shake_pitch, double shake_roll) {
  auto swept = [&](double max_rad, double sweep, double shake) {
    const double s = std::min(shake_rad, max_rad);
    return (max_rad - s) * sweep + s * shake;
  };
  if (cfg.max_pitch_deg > 0.0)
    base.pitch = swept(cfg.max_pitch_deg * kDeg, Sweep(t, 11.0, ph[0], ph[1]), shake_pitch);
  if (cfg.max_roll_deg > 0.0)
    base.roll = swept(cfg.max_roll_deg * kDeg, Sweep(t, 9.0, ph[2], ph[3]), shake_roll);
  return base;
}

}  // namespace

void TrajectoryConfig::Validate() const {
  auto fail = [](const std::string& w) { throw std::invalid_argument("TrajectoryConfig: " + w); };
  if (frames <= 0) fail("frames must be > 0");
  if (!(rate_hz > 0)) fail("rate_hz must be > 0");
  if (!(speed_mps > 0)) fail("speed_mps must be > 0");
  if (!(height_min_m > 0 && height_min_m <= height_max_m))
    fail("need 0 < height_min_m <= height_max_m");
  if (!(clearance_m >= 0)) fail("clearance_m must be >= 0");
  if (max_attempts <= 0) fail("max_attempts must be > 0");
  if (yaw_sweep_deg < 0 || shake_rot_deg < 0 || shake_trans_m < 0) fail("amplitudes must be >= 0");
  if (!(max_roll_deg >= 0 && max_roll_deg <= 90)) fail("max_roll_deg must be in [0, 90] degrees");
  if (!(max_pitch_deg >= 0 && max_pitch_deg <= 80))
    fail("max_pitch_deg must be in [0, 80] degrees");
  if (laps < 0 || laps > 100) fail("laps must be in [0, 100]");
}

void OdometryConfig::Validate() const {
  if (trans_sigma_per_m < 0 || rot_sigma_deg_per_m < 0 || rot_sigma_deg_per_rad < 0 ||
      scale_sigma < 0)
    throw std::invalid_argument("OdometryConfig: sigmas must be >= 0");
}

Eigen::Isometry3d PoseFromYawPitchRoll(const Vector3d& eye, double yaw, double pitch, double roll) {
  const Vector3d z(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                   std::sin(pitch));
  const Vector3d x0 = z.cross(Vector3d::UnitZ()).normalized();
  const Vector3d y0 = z.cross(x0);
  const Vector3d x = std::cos(roll) * x0 + std::sin(roll) * y0;
  const Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

Trajectory GenerateTrajectory(const SceneModel& scene, const TrajectoryConfig& cfg, uint64_t seed) {
  cfg.Validate();
  const auto& desc = scene.description;
  const double zmid = 0.5 * (cfg.height_min_m + cfg.height_max_m);
  if (cfg.height_max_m > desc.ceiling_height_m - cfg.clearance_m) {
    throw std::runtime_error("trajectory: camera height " + std::to_string(cfg.height_max_m) +
                             " m leaves no clearance below the ceiling of '" + desc.name + "'");
  }
  const double dt = 1.0 / cfg.rate_hz;
  const double needed_m = cfg.frames * dt * cfg.speed_mps * 1.35 + 1.0;
  const std::vector<Door> doors = FindDoors(scene);
  std::string last_problem = "no room has a free point with the clearance";

  for (int attempt = 0; attempt < cfg.max_attempts; ++attempt) {
    Rng rng(Hash64(seed, 0x7AA7ull + static_cast<uint64_t>(attempt)));
    const double margin = cfg.clearance_m + 0.25;
    // 1. Waypoints.
    std::vector<Vector2d> pts;
    if (!desc.waypoints.empty()) {
      pts = WaypointRoute(desc, needed_m, cfg.laps);
    } else {
      pts = TourRoute(scene, doors, margin, zmid, rng, needed_m, cfg.laps);
      if (pts.size() < 2) {
        last_problem = "no room has free points with " + std::to_string(margin) + " m clearance";
        continue;
      }
    }
    // 2. Smooth path, densified more on later attempts so it hugs the polyline.
    const double dens = attempt < 2 ? 10.0 : std::max(0.15, 1.2 / (1 + attempt / 2));
    const std::vector<Vector2d> dense = Spline(Densify(pts, dens));
    std::vector<double> arc(dense.size(), 0.0);
    for (size_t i = 1; i < dense.size(); ++i)
      arc[i] = arc[i - 1] + (dense[i] - dense[i - 1]).norm();
    // 3. Resample at a slowly varying speed.
    const double ph[8] = {rng.Uniform(0, 6.3), rng.Uniform(0, 6.3), rng.Uniform(0, 6.3),
                          rng.Uniform(0, 6.3), rng.Uniform(0, 6.3), rng.Uniform(0, 6.3),
                          rng.Uniform(0, 6.3), rng.Uniform(0, 6.3)};
    std::vector<Vector2d> xy(static_cast<size_t>(cfg.frames));
    std::vector<double> heading(xy.size());
    const double speed = cfg.laps > 0 ? FittedSpeed(arc.back(), cfg, ph[0]) : cfg.speed_mps;
    double s = 0;
    size_t seg = 0;
    for (int i = 0; i < cfg.frames; ++i) {
      const double t = i * dt;
      const double target = std::min(s, arc.back());
      while (seg + 1 < arc.size() && arc[seg + 1] < target) ++seg;
      const size_t j = std::min(seg + 1, dense.size() - 1);
      const double span = arc[j] - arc[seg];
      const double a = span > 1e-9 ? (target - arc[seg]) / span : 0.0;
      xy[static_cast<size_t>(i)] = dense[seg] + a * (dense[j] - dense[seg]);
      s += speed * dt * (1.0 + 0.3 * std::sin(2 * M_PI * t / 9.0 + ph[0]));
    }
    // Heading from the path tangent over +-0.5 s (kept when the camera barely moves).
    for (int i = 0; i < cfg.frames; ++i) {
      const int n = static_cast<int>(cfg.rate_hz * 0.5);
      const Vector2d d = xy[static_cast<size_t>(std::min(cfg.frames - 1, i + n))] -
                         xy[static_cast<size_t>(std::max(0, i - n))];
      heading[static_cast<size_t>(i)] =
          d.norm() > 1e-3 ? std::atan2(d.y(), d.x()) : (i > 0 ? heading[i - 1] : 0.0);
    }
    // 4. View direction: heading + sweep, turned toward open space; then smoothed.
    std::vector<double> yaw(xy.size()), z(xy.size());
    const double sweep = cfg.yaw_sweep_deg * kDeg;
    for (size_t i = 0; i < xy.size(); ++i) {
      const double t = static_cast<double>(i) * dt;
      z[i] = zmid +
             0.5 * (cfg.height_max_m - cfg.height_min_m) * std::sin(2 * M_PI * t / 11.0 + ph[1]);
      const double want = heading[i] + sweep *
                                           (std::sin(2 * M_PI * t / 8.0 + ph[2]) +
                                            0.35 * std::sin(2 * M_PI * t / 3.1 + ph[3])) /
                                           1.35;
      double best = want, best_free = -1;
      for (double off : {0.0, 20.0, -20.0, 40.0, -40.0, 60.0, -60.0, 90.0, -90.0, 135.0, -135.0}) {
        const double y = want + off * kDeg;
        const double free = FreeDistance(scene, xy[i], Vector2d(std::cos(y), std::sin(y)), z[i]);
        if (free >= 1.8) {
          best = y;
          break;
        }
        if (free > best_free) {
          best_free = free;
          best = y;
        }
      }
      if (i > 0) {  // unwrap
        while (best - yaw[i - 1] > M_PI) best -= 2 * M_PI;
        while (best - yaw[i - 1] < -M_PI) best += 2 * M_PI;
      }
      yaw[i] = best;
    }
    yaw = Smooth(yaw, static_cast<int>(cfg.rate_hz * 0.4));
    // 5. Poses with shake (and the optional strong tilt, from its own generator so that the
    // default walk stays the same); check the free space.
    Trajectory traj;
    bool ok = true;
    const double sr = cfg.shake_rot_deg * kDeg, st = cfg.shake_trans_m;
    Rng tilt_rng(Hash64(seed, 0x7117ull + static_cast<uint64_t>(attempt)));
    const std::array<double, 4> tilt_ph{tilt_rng.Uniform(0, 6.3), tilt_rng.Uniform(0, 6.3),
                                        tilt_rng.Uniform(0, 6.3), tilt_rng.Uniform(0, 6.3)};
    for (size_t i = 0; i < xy.size() && ok; ++i) {
      const double t = static_cast<double>(i) * dt;
      auto shake = [&](double phase) {
        return (std::sin(2 * M_PI * 5.3 * t + phase) +
                0.6 * std::sin(2 * M_PI * 8.7 * t + 2 * phase)) /
               1.6;
      };
      const Tilt base{cfg.pitch_deg * kDeg + 6.0 * kDeg * std::sin(2 * M_PI * t / 6.3 + ph[4]) +
                          sr * shake(ph[5]),
                      1.5 * kDeg * std::sin(2 * M_PI * t / 9.7 + ph[6]) + sr * shake(ph[7])};
      const auto [pitch, roll] =
          HandHeldTilt(cfg, tilt_ph, t, base, sr, shake(ph[5]), shake(ph[7]));
      const Vector3d eye(xy[i].x() + st * shake(1.0 + ph[0]), xy[i].y() + st * shake(2.0 + ph[1]),
                         z[i] + st * shake(3.0 + ph[2]));
      const Eigen::Isometry3d T =
          PoseFromYawPitchRoll(eye, yaw[i] + sr * shake(ph[3] + 0.5), pitch, roll);
      if (scene.RoomAt(eye.head<2>()) < 0) {
        ok = false;
        last_problem = "the path leaves the building at " + Pt(eye.head<2>());
      } else if (scene.Clearance(eye) < cfg.clearance_m) {
        ok = false;
        last_problem = "the path passes within " + std::to_string(cfg.clearance_m) +
                       " m of a wall or furniture at " + Pt(eye.head<2>());
      }
      traj.timestamps_s.push_back(cfg.start_time_s + t);
      traj.T_world_camera.push_back(T);
    }
    if (ok) return traj;
  }
  throw std::runtime_error("trajectory: no collision-free camera path in scene '" + desc.name +
                           "' after " + std::to_string(cfg.max_attempts) +
                           " attempts: " + last_problem);
}

double RouteLengthM(const Trajectory& traj) {
  double l = 0.0;
  for (size_t i = 1; i < traj.T_world_camera.size(); ++i) {
    l += (traj.T_world_camera[i].translation() - traj.T_world_camera[i - 1].translation())
             .head<2>()
             .norm();
  }
  return l;
}

std::vector<Eigen::Isometry3d> SimulateOdometry(const std::vector<Eigen::Isometry3d>& gt,
                                                const OdometryConfig& cfg, uint64_t seed) {
  cfg.Validate();
  std::vector<Eigen::Isometry3d> out;
  if (gt.empty()) return out;
  Rng rng(Hash64(seed, 0x0D0ull));
  const double scale = 1.0 + cfg.scale_sigma * rng.Normal();
  out.push_back(gt[0]);
  for (size_t i = 1; i < gt.size(); ++i) {
    const Eigen::Isometry3d rel = gt[i - 1].inverse() * gt[i];
    const double dist = rel.translation().norm();
    const double angle = Eigen::AngleAxisd(rel.linear()).angle();
    const double st = cfg.trans_sigma_per_m * dist;
    const double sr = (cfg.rot_sigma_deg_per_m * dist + cfg.rot_sigma_deg_per_rad * angle) * kDeg;
    const Vector3d dtv(st * rng.Normal(), st * rng.Normal(), st * rng.Normal());
    const Vector3d drv(sr * rng.Normal(), sr * rng.Normal(), sr * rng.Normal());
    Eigen::Isometry3d noisy = rel;
    noisy.translation() = scale * rel.translation() + dtv;
    if (drv.norm() > 0)
      noisy.linear() =
          rel.linear() * Eigen::AngleAxisd(drv.norm(), drv.normalized()).toRotationMatrix();
    out.push_back(out.back() * noisy);
  }
  return out;
}

}  // namespace strux::synth
