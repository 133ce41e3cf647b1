// libFuzzer target: 4x4 pose files (ScanNet pose/N.txt, 7-Scenes frame-N.pose.txt).
#include <cstdint>
#include <sstream>

#include "fuzz/fuzz_util.hpp"
#include "io/seven_scenes_poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(strux::fuzz::Text(data, size));
  try {
    (void)strux::io::ParsePoseMatrix(in, "fuzz.pose.txt");
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
