#include "apps/progress.hpp"

#include <algorithm>
#include <cstdio>

namespace strux::apps {

using Clock = std::chrono::steady_clock;

void Progress::OnResult(const RgbdFrame& frame, const pipeline::FrameResult&) {
  const auto k = std::lower_bound(selected_.begin(), selected_.end(), frame.index);
  std::lock_guard<std::mutex> lock(mu_);
  Draw(static_cast<size_t>(k - selected_.begin()) + 1, false);
}

void Progress::Warn(const std::string& line) {
  std::lock_guard<std::mutex> lock(mu_);
  if (enabled_ && shown_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s\n", line.c_str());
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!enabled_) return;
  Draw(selected_.size(), true);
  std::fprintf(stderr, "\n");
}

void Progress::Draw(size_t done, bool force) {
  if (!enabled_) return;
  const auto now = Clock::now();
  if (!force && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double s = std::chrono::duration<double>(now - start_).count();
  const double fps = s > 0 ? done / s : 0.0;
  constexpr int kWidth = 30;
  const size_t total = selected_.size();
  const int filled = total ? static_cast<int>(kWidth * done / total) : kWidth;
  std::fprintf(stderr, "\r\033[K[%s%s] %zu/%zu  %.1f frames/s", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, ' ').c_str(), done, total, fps);
  std::fflush(stderr);
  shown_ = true;
}

}  // namespace strux::apps
