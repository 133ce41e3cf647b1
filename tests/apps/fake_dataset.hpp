#pragma once
/// \file fake_dataset.hpp
/// An in-memory io::Dataset for the apps unit tests: a small box room (tests/common) seen from a
/// camera turning on the spot, posed, with gravity -z; chosen frames throw io::BadFrameError as
/// an unreadable file would.

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "io/dataset.hpp"
#include "tests/common/analytic_scene.hpp"

namespace strux::testing {

class FakeRoomDataset final : public io::Dataset {
 public:
  /// `frames` rendered frames at 160 x 120; Read(i) throws BadFrameError for i in `bad`.
  explicit FakeRoomDataset(int frames, std::set<size_t> bad = {}) : bad_(std::move(bad)) {
    const auto scene = BoxRoom();
    for (int i = 0; i < frames; ++i) {
      const double yaw = 0.3 * i;
      const Eigen::Vector3d eye(2.5, 2.0, 1.4);
      const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), -0.4);
      RgbdFrame f;
      f.index = static_cast<size_t>(i);
      f.timestamp = 1.0 + i / 30.0;
      f.depth_name = std::to_string(i) + ".png";
      f.camera = kCamera;
      f.T_world_camera = LookAt(eye, target);
      f.depth = Render(scene, kCamera, *f.T_world_camera, true, 10 + i).depth;
      frames_.push_back(std::move(f));
    }
  }
  size_t size() const override { return frames_.size(); }
  RgbdFrame Read(size_t index) const override {
    if (bad_.count(index)) throw io::BadFrameError(Path(index), "cannot decode image");
    return frames_.at(index);
  }
  PinholeCamera Camera() const override { return kCamera; }
  std::optional<Eigen::Vector3d> GravityWorld() const override { return -Eigen::Vector3d::UnitZ(); }
  std::string Describe() const override {
    return "fake:room (" + std::to_string(frames_.size()) + " frames)";
  }
  /// The file name a bad frame's error names.
  static std::string Path(size_t index) { return "fake/depth/" + std::to_string(index) + ".png"; }

  static constexpr PinholeCamera kCamera{130.0, 130.0, 79.5, 59.5, 160, 120};

 private:
  std::vector<RgbdFrame> frames_;
  std::set<size_t> bad_;
};

}  // namespace strux::testing
