#include "io/posed_dataset.hpp"

#include <utility>

namespace strux::io {
namespace {

class TrajectoryDataset final : public Dataset {
 public:
  TrajectoryDataset(std::unique_ptr<Dataset> base, Trajectory trajectory, double max_gap_s)
      : base_(std::move(base)), trajectory_(std::move(trajectory)), max_gap_s_(max_gap_s) {}
  size_t size() const override { return base_->size(); }
  RgbdFrame Read(size_t index) const override {
    RgbdFrame f = base_->Read(index);
    f.T_world_camera.reset();
    const auto& s = trajectory_.samples;
    if (s.empty()) return f;
    // A frame just outside the trajectory takes its end pose (within max_gap_s).
    const double t =
        f.timestamp < s.front().timestamp && s.front().timestamp - f.timestamp <= max_gap_s_
            ? s.front().timestamp
        : f.timestamp > s.back().timestamp && f.timestamp - s.back().timestamp <= max_gap_s_
            ? s.back().timestamp
            : f.timestamp;
    const InterpolatedPose p = InterpolatePose(trajectory_, t);
    if (!p.problem.empty()) throw BadFrameError(trajectory_.path, p.problem);
    f.T_world_camera = p.T_world_camera;
    return f;
  }
  PinholeCamera Camera() const override { return base_->Camera(); }
  std::string Describe() const override {
    return base_->Describe() + " with poses from " + trajectory_.path;
  }
  size_t samples() const { return trajectory_.samples.size(); }
  const std::string& path() const { return trajectory_.path; }

 private:
  std::unique_ptr<Dataset> base_;
  Trajectory trajectory_;
  double max_gap_s_;
};

}  // namespace

void CheckPoseCount(const Dataset& posed, size_t selected_frames) {
  const auto* t = dynamic_cast<const TrajectoryDataset*>(&posed);
  if (t == nullptr || t->samples() >= selected_frames) return;
  throw BadDatasetError(t->path(), "has " + std::to_string(t->samples()) + " poses for " +
                                       std::to_string(selected_frames) +
                                       " selected frames (expected one pose per frame or more)");
}

std::unique_ptr<Dataset> WithTrajectory(std::unique_ptr<Dataset> base, const std::string& path,
                                        double max_gap_s) {
  Trajectory traj = ReadTumTrajectory(path);
  for (const StampedPose& s : traj.samples) {
    if (!s.finite) throw BadDatasetError(path, "line " + std::to_string(s.line) + ": " + s.problem);
  }
  return std::make_unique<TrajectoryDataset>(std::move(base), std::move(traj), max_gap_s);
}

}  // namespace strux::io
