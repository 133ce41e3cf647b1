#include "strux/rooms/doors.hpp"

#include <algorithm>
#include <cmath>

namespace strux::rooms {

namespace {

// Spaces found by probing `distance` either side of `center` along the wall normal.
std::vector<int> ProbeSpaces(const WallLine2d& w, const Eigen::Vector2d& center, double distance,
                             const Grid& grid, const std::vector<int>& space_of) {
  std::vector<int> spaces;
  for (double side : {1.0, -1.0}) {
    const int i = grid.IndexOf(center + side * distance * w.normal);
    if (i >= 0 && space_of[i] >= 0) spaces.push_back(space_of[i]);
  }
  std::sort(spaces.begin(), spaces.end());
  spaces.erase(std::unique(spaces.begin(), spaces.end()), spaces.end());
  return spaces;
}

// Parameters along `w` where the camera path crosses its line within its closed spans.
std::vector<double> PathCrossings(const WallLine2d& w, const std::vector<Interval>& spans,
                                  const std::vector<Eigen::Vector2d>& path_2d) {
  std::vector<double> out;
  for (size_t k = 1; k < path_2d.size(); ++k) {
    const double d0 = w.Distance(path_2d[k - 1]), d1 = w.Distance(path_2d[k]);
    if ((d0 > 0.0) == (d1 > 0.0)) continue;
    const Eigen::Vector2d x = path_2d[k - 1] + d0 / (d0 - d1) * (path_2d[k] - path_2d[k - 1]);
    const double s = w.Param(x);
    for (const Interval& span : spans) {
      if (s >= span.first && s <= span.second) out.push_back(s);
    }
  }
  return out;
}

bool SharesSpace(const PlanDoor& a, const PlanDoor& b) {
  return std::any_of(a.spaces.begin(), a.spaces.end(), [&](int s) {
    return std::find(b.spaces.begin(), b.spaces.end(), s) != b.spaces.end();
  });
}

// Adds `door` or merges it into a door it duplicates: centres within door_dedupe_m (two faces
// of a partition), or within half the widest door when one of them is a crossing of unknown
// width (the camera walked through the same door at two places).
void AddDoor(PlanDoor door, const RoomConfig& config, std::vector<PlanDoor>* doors) {
  for (PlanDoor& d : *doors) {
    const double dist = (d.center - door.center).norm();
    const bool unknown = d.width_m <= 0.0 || door.width_m <= 0.0;
    const bool same = dist <= config.door_dedupe_m ||
                      (unknown && dist <= 0.5 * config.door_max_width_m && SharesSpace(d, door));
    if (!same) continue;
    if (d.width_m <= 0.0 && door.width_m > 0.0) d.center = door.center;
    d.spaces.insert(d.spaces.end(), door.spaces.begin(), door.spaces.end());
    std::sort(d.spaces.begin(), d.spaces.end());
    d.spaces.erase(std::unique(d.spaces.begin(), d.spaces.end()), d.spaces.end());
    if (d.width_m <= 0.0) d.width_m = door.width_m;
    return;
  }
  doors->push_back(std::move(door));
}

// Doors of one wall: crossed gaps and crossings first, then gaps joining two spaces.
void WallDoors(int index, const WallLine2d& w, const std::vector<Interval>& spans, const Grid& grid,
               const std::vector<int>& space_of, const std::vector<Eigen::Vector2d>& path_2d,
               const RoomConfig& config, std::vector<PlanDoor>* doors) {
  std::vector<Interval> gaps;
  for (const Interval& g : Gaps(w.observed)) {
    const double width = g.second - g.first;
    if (width >= config.door_min_width_m && width <= config.door_max_width_m) gaps.push_back(g);
  }
  std::vector<bool> crossed(gaps.size(), false);
  for (double s : PathCrossings(w, spans, path_2d)) {
    PlanDoor door{index, w.At(s), 0.0, {}};
    for (size_t g = 0; g < gaps.size(); ++g) {
      if (s < gaps[g].first - config.door_dedupe_m || s > gaps[g].second + config.door_dedupe_m)
        continue;
      crossed[g] = true;
      door.center = w.At(0.5 * (gaps[g].first + gaps[g].second));
      door.width_m = gaps[g].second - gaps[g].first;
    }
    door.spaces = ProbeSpaces(w, door.center, config.door_probe_m, grid, space_of);
    if (!door.spaces.empty()) AddDoor(std::move(door), config, doors);
  }
  for (size_t g = 0; g < gaps.size(); ++g) {
    if (crossed[g]) continue;
    const Eigen::Vector2d c = w.At(0.5 * (gaps[g].first + gaps[g].second));
    std::vector<int> spaces = ProbeSpaces(w, c, config.door_probe_m, grid, space_of);
    if (spaces.size() < 2) continue;
    AddDoor({index, c, gaps[g].second - gaps[g].first, std::move(spaces)}, config, doors);
  }
}

}  // namespace

std::vector<PlanDoor> FindDoors(const std::vector<WallLine2d>& walls,
                                const std::vector<bool>& active,
                                const std::vector<std::vector<Interval>>& spans, const Grid& grid,
                                const std::vector<int>& space_of,
                                const std::vector<Eigen::Vector2d>& path_2d,
                                const RoomConfig& config) {
  std::vector<PlanDoor> doors;
  for (size_t i = 0; i < walls.size(); ++i) {
    if (!active[i]) continue;
    WallDoors(static_cast<int>(i), walls[i], spans[i], grid, space_of, path_2d, config, &doors);
  }
  return doors;
}

}  // namespace strux::rooms
