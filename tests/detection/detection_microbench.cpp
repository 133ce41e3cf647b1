/// \file detection_microbench.cpp
/// Google Benchmark of PlaneDetector::Detect, from the raw DepthImage to the final planes.
/// Real frames: the 50 redkitchen frames (7-Scenes, 640x480), one frame per iteration, cycling.
/// Analytic: a noisy 640x480 box-room frame. Run on one core for the per-frame figures:
///   taskset -c 0 build-detection/bin/detection_microbench --benchmark_repetitions=5
/// (the *_median rows are the median over repetitions of the mean time per frame; the
/// median_cpu_ms counter is the median per-frame thread CPU time over all frames).

#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "strux/detection/plane_detector.hpp"
#include "tests/common/analytic_scene.hpp"
#include "tests/common/redkitchen.hpp"

namespace {

using strux::detection::Method;
using strux::detection::PlaneDetector;
using strux::detection::PlaneDetectorConfig;

/// CPU time of the calling thread, milliseconds.
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

const std::optional<std::vector<strux::RgbdFrame>>& Frames() {
  static const auto frames = strux::testing::LoadRedkitchen(
      std::string(STRUX_SHARED_DATA_DIR) + "/redkitchen-150-199", /*load_color=*/false);
  return frames;
}

/// `cold`: as in strux-bench, where other methods run between two frames of one method, the
/// caches are flushed between frames (untimed) and the previous result is freed inside the
/// timed call.
void RunReal(benchmark::State& state, Method method, int stride, bool cold = false) {
  const auto& frames = Frames();
  if (!frames) {
    state.SkipWithError("redkitchen data absent");
    return;
  }
  PlaneDetectorConfig cfg;
  cfg.method = method;
  // The sampling angle of `stride` pixels at the redkitchen focal length (585 px).
  cfg.preprocess.sample_angle_deg = std::atan(stride / 585.0) * 180.0 / M_PI;
  PlaneDetector detector(cfg);
  size_t i = 0, planes = 0;
  std::vector<double> cpu_ms;
  std::vector<char> flush(cold ? 64 << 20 : 0);
  strux::detection::PlaneDetectionResult res;
  for (auto _ : state) {
    const auto& f = (*frames)[i++ % frames->size()];
    for (size_t b = 0; b < flush.size(); b += 64) flush[b] = static_cast<char>(b + i);
    benchmark::ClobberMemory();
    const double t0 = ThreadCpuMs();
    res = detector.Detect(f.depth, f.camera);
    cpu_ms.push_back(ThreadCpuMs() - t0);
    planes += res.planes.size();
    benchmark::DoNotOptimize(res);
    if (!cold) res = {};
  }
  state.counters["planes/frame"] =
      benchmark::Counter(static_cast<double>(planes) / static_cast<double>(state.iterations()));
  // Median per-frame thread CPU time: robust to other processes sharing the core.
  std::nth_element(cpu_ms.begin(), cpu_ms.begin() + cpu_ms.size() / 2, cpu_ms.end());
  state.counters["median_cpu_ms"] = benchmark::Counter(cpu_ms[cpu_ms.size() / 2]);
}

void RunAnalytic(benchmark::State& state, Method method) {
  strux::testing::Scene scene = strux::testing::BoxRoom();
  strux::testing::AddBox(scene, {1.8, 1.4, 0.0}, {3.2, 2.4, 0.75}, 7);
  const strux::PinholeCamera cam;
  const auto frame = strux::testing::Render(
      scene, cam, strux::testing::LookAt({0.6, 0.5, 1.6}, {2.6, 2.0, 0.3}), true, 1);
  PlaneDetectorConfig cfg;
  cfg.method = method;
  PlaneDetector detector(cfg);
  for (auto _ : state) {
    auto res = detector.Detect(frame.depth, cam);
    benchmark::DoNotOptimize(res);
  }
}

void BM_OrganizedRedkitchen(benchmark::State& s) { RunReal(s, Method::kOrganized, 2); }
void BM_OrganizedRedkitchenCold(benchmark::State& s) {
  RunReal(s, Method::kOrganized, 2, /*cold=*/true);
}
void BM_RansacRedkitchen(benchmark::State& s) { RunReal(s, Method::kRansac, 2); }
void BM_RansacRedkitchenStride4(benchmark::State& s) { RunReal(s, Method::kRansac, 4); }
void BM_OrganizedAnalytic(benchmark::State& s) { RunAnalytic(s, Method::kOrganized); }
void BM_RansacAnalytic(benchmark::State& s) { RunAnalytic(s, Method::kRansac); }

BENCHMARK(BM_OrganizedRedkitchen)->Unit(benchmark::kMillisecond)->MinTime(1.0);
// Exactly one pass over the 50 frames, for instruction counts that repeat between runs:
//   valgrind --tool=callgrind --toggle-collect='*PlaneDetector::Detect*'
//     build/bin/detection_microbench --benchmark_filter=OrganizedRedkitchen/iterations
BENCHMARK(BM_OrganizedRedkitchen)->Unit(benchmark::kMillisecond)->Iterations(50);
BENCHMARK(BM_OrganizedRedkitchenCold)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_RansacRedkitchen)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_RansacRedkitchenStride4)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_OrganizedAnalytic)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_RansacAnalytic)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
