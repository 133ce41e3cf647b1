#pragma once
/// \file keyframes.hpp
/// Keyframe-only mode (paper, "Proposed Method"): process every k-th frame, or the frames past a
/// motion threshold when poses are known.

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <stdexcept>
#include <utility>

#include "strux/geometry/config.hpp"
#include "strux/geometry/frame.hpp"

namespace strux::pipeline {

/// Which frames the pipeline processes.
enum class KeyframeMode {
  kAll,     ///< Every frame.
  kEveryN,  ///< Every every_n-th frame (counted from the first).
  kMotion,  ///< Frames whose pose moved past a threshold since the last keyframe; every_n-th
            ///< frame when a frame has no pose.
};

/// Configuration of KeyframeSelector.
struct KeyframeConfig {
  KeyframeMode mode = KeyframeMode::kAll;  ///< Selection rule.
  int every_n = 1;                         ///< k for kEveryN (and unposed frames in kMotion).
  double min_translation_m = 0.10;         ///< kMotion: translation since the last keyframe, m.
  double min_rotation_deg = 10.0;          ///< kMotion: rotation since the last keyframe, deg.

  void Validate() const {
    if (every_n < 1) throw std::invalid_argument("KeyframeConfig: every_n must be >= 1");
    if (!(min_translation_m >= 0.0 && min_rotation_deg >= 0.0))
      throw std::invalid_argument("KeyframeConfig: motion thresholds must be >= 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("mode", self.mode);
    v("every_n", self.every_n);
    v("min_translation_m", self.min_translation_m);
    v("min_rotation_deg", self.min_rotation_deg);
  }
};

/// Decides per frame whether it is a keyframe. Stateful: call Update once per frame, in order.
class KeyframeSelector {
 public:
  /// Validates `config` (std::invalid_argument).
  explicit KeyframeSelector(const KeyframeConfig& config) : config_(config) { config_.Validate(); }

  /// True when `frame` is a keyframe; the first frame always is.
  bool Update(const RgbdFrame& frame) {
    const bool first = count_ == 0;
    ++count_;
    bool key = first;
    if (!first) {
      switch (config_.mode) {
        case KeyframeMode::kAll:
          key = true;
          break;
        case KeyframeMode::kEveryN:
          key = since_last_ + 1 >= config_.every_n;
          break;
        case KeyframeMode::kMotion:
          if (frame.T_world_camera && last_pose_) {
            const Eigen::Isometry3d rel = last_pose_->inverse() * *frame.T_world_camera;
            const double rot_deg = Eigen::AngleAxisd(rel.linear()).angle() * 180.0 / M_PI;
            key = rel.translation().norm() >= config_.min_translation_m ||
                  rot_deg >= config_.min_rotation_deg;
          } else {
            key = since_last_ + 1 >= config_.every_n;
          }
          break;
      }
    }
    if (key) {
      since_last_ = 0;
      if (frame.T_world_camera) last_pose_ = frame.T_world_camera;
    } else {
      ++since_last_;
    }
    return key;
  }

 private:
  KeyframeConfig config_;
  long count_ = 0;
  int since_last_ = 0;
  std::optional<Eigen::Isometry3d> last_pose_;
};

}  // namespace strux::pipeline

namespace strux {
template <>
struct EnumNames<pipeline::KeyframeMode> {
  using K = pipeline::KeyframeMode;
  static constexpr std::array<std::pair<K, const char*>, 3> kTable{
      {{K::kAll, "all"}, {K::kEveryN, "every_n"}, {K::kMotion, "motion"}}};
};
}  // namespace strux
