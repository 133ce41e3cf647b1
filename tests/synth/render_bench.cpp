/// synth_render_bench: median ray-casting time per 640x480 frame along a preset's trajectory.
/// Not a test (no timing assertions in tests). Run pinned to one core:
///   taskset -c 0 build/tests/synth_render_bench [preset] [frames]
/// Prints wall-clock and thread-CPU medians (CPU time is robust to other load on the core).
#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/trajectory.hpp"

namespace {
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  using namespace strux::synth;
  // As in `strux synth`: keep per-frame buffers on the heap (no page faults per frame).
  if (!std::getenv("BENCH_NO_MALLOPT")) {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  }
  const std::string preset = argc > 1 ? argv[1] : "apartment";
  const int frames = argc > 2 ? std::atoi(argv[2]) : 100;
  const SceneModel scene = BuildScene(MakePreset(preset, 1));
  TrajectoryConfig tc;
  tc.frames = frames;
  tc.rate_hz = 3.0;  // spread the frames over a long walk
  const Trajectory traj = GenerateTrajectory(scene, tc, 1);
  Renderer renderer(scene, RenderConfig{});
  std::vector<double> wall, cpu;
  size_t sink = 0;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = ThreadCpuMs();
    const RenderedFrame f = renderer.Render(traj.T_world_camera[static_cast<size_t>(i)], i);
    cpu.push_back(ThreadCpuMs() - c0);
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    sink += f.depth.raw.data[static_cast<size_t>(i) % f.depth.raw.data.size()];
  }
  std::printf(
      "%s: %d frames 640x480, %zu surfaces: median %.2f ms wall, %.2f ms thread CPU "
      "(min %.2f, max %.2f CPU) [%zu]\n",
      preset.c_str(), frames, scene.surfaces.size(), Median(wall), Median(cpu),
      *std::min_element(cpu.begin(), cpu.end()), *std::max_element(cpu.begin(), cpu.end()),
      sink % 2);
  return 0;
}
