#include "strux/components/floor_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace strux::components {

FloorTracker::FloorTracker(const FloorTrackerConfig& config) : config_(config) {
  config_.Validate();
}

void FloorTracker::Reset() {
  bins_.clear();
  scale_ = 1.0;
  reference_.reset();
  reference_plane_.reset();
}

void FloorTracker::Update(const std::vector<FloorObservation>& observations) {
  // Decay by growing the weight of new votes; old votes keep theirs (one multiply per frame).
  if (config_.half_life_frames > 0.0) scale_ *= std::exp2(1.0 / config_.half_life_frames);
  std::set<int64_t> voted;
  for (const FloorObservation& o : observations) {
    if (!std::isfinite(o.height_m) || !(o.weight > 0.0)) continue;
    const int64_t b = static_cast<int64_t>(std::floor(o.height_m / config_.bin_m));
    Bin& bin = bins_[b];
    const double w = std::min(o.weight, 1.0) * scale_;
    bin.weight += w;
    bin.height += w * o.height_m;
    bin.normal += w * o.normal_world;
    bin.centroid += w * o.centroid_world;
    if (voted.insert(b).second) bin.frames += scale_;
  }
  Rescale();
  FindReference();
}

void FloorTracker::Rescale() {
  // Bins whose votes have decayed to nothing are dropped (bounded memory); the scale is brought
  // back to 1 before it can overflow.
  for (auto it = bins_.begin(); it != bins_.end();) {
    it = it->second.frames < 1e-3 * scale_ ? bins_.erase(it) : std::next(it);
  }
  if (scale_ < 1e6) return;
  for (auto& [b, bin] : bins_) {
    bin.weight /= scale_;
    bin.height /= scale_;
    bin.frames /= scale_;
    bin.normal /= scale_;
    bin.centroid /= scale_;
  }
  scale_ = 1.0;
}

void FloorTracker::FindReference() {
  reference_.reset();
  reference_plane_.reset();
  if (bins_.empty()) return;
  const int64_t reach = static_cast<int64_t>(std::floor(config_.band_m / config_.bin_m));
  // Support of every bin: the votes within band_m of it (a window over the sorted bins).
  struct Support {
    int64_t bin;
    double weight, frames, height;
    Eigen::Vector3d normal, centroid;
  };
  std::vector<Support> s;
  for (const auto& [b, bin] : bins_) {
    Support x{b, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    for (auto it = bins_.lower_bound(b - reach); it != bins_.end() && it->first <= b + reach;
         ++it) {
      x.weight += it->second.weight;
      x.frames += it->second.frames;
      x.height += it->second.height;
      x.normal += it->second.normal;
      x.centroid += it->second.centroid;
    }
    s.push_back(x);
  }
  // Votes of k frames ago count 2^(-k / half_life): a mode that min_support_frames recent frames
  // support sums to just under that many, hence the half-frame slack.
  const double need_frames = (config_.min_support_frames - 0.5) * scale_;
  double strongest = 0.0;
  for (const Support& x : s) {
    if (x.frames >= need_frames) strongest = std::max(strongest, x.weight);
  }
  if (strongest <= 0.0) return;
  // The lowest qualifying bin, climbed to its local maximum of support: the floor's mode.
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i].frames < need_frames || s[i].weight < config_.min_support_fraction * strongest)
      continue;
    size_t top = i;
    while (top + 1 < s.size() && s[top + 1].bin - s[top].bin <= reach &&
           s[top + 1].weight >= s[top].weight)
      ++top;
    const Support& m = s[top];
    reference_ = m.height / m.weight;
    if (m.normal.norm() > 1e-9)
      reference_plane_ = Plane::FromPointNormal(m.centroid / m.weight, m.normal.normalized());
    return;
  }
}

}  // namespace strux::components
