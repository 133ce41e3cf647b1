// libFuzzer target: TUM trajectory files (groundtruth.txt, --poses) and pose interpolation.
#include <cstdint>
#include <sstream>

#include "fuzz/fuzz_util.hpp"
#include "io/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(strux::fuzz::Text(data, size));
  try {
    const strux::io::Trajectory t = strux::io::ParseTumTrajectory(in, "fuzz-trajectory.txt");
    if (!t.samples.empty()) {
      const double t0 = t.samples.front().timestamp, t1 = t.samples.back().timestamp;
      for (const double a : {0.0, 0.3, 0.5, 1.0})
        (void)strux::io::InterpolatePose(t, t0 + a * (t1 - t0));
    }
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
