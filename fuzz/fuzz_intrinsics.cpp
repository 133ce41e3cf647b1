// libFuzzer target: intrinsics files. The input becomes intrinsics.txt of a TUM folder (strux
// synth's "fx fy cx cy [width height]") and camera-intrinsics.txt of a 7-Scenes folder (3x3 K),
// each holding one valid frame; both folders are opened and read.
#include <unistd.h>

#include <cstdint>

#include "fuzz/dataset_scratch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string tum = [] {
    const std::string dir = strux::fuzz::FrameFolder("intr-tum");
    strux::fuzz::WriteFile(dir + "/depth.txt", "1.0 d.png\n");
    strux::fuzz::WriteFile(dir + "/rgb.txt", "1.0 c.png\n");
    return dir;
  }();
  static const std::string seven = [] {
    const std::string dir = strux::fuzz::FrameFolder("intr-7scenes");
    ::symlink((dir + "/d.png").c_str(), (dir + "/frame-000000.depth.png").c_str());
    ::symlink((dir + "/c.png").c_str(), (dir + "/frame-000000.color.png").c_str());
    strux::fuzz::WriteFile(dir + "/frame-000000.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    return dir;
  }();
  strux::fuzz::WriteFile(tum + "/intrinsics.txt", data, size);
  strux::fuzz::OpenAndRead("tum:" + tum);
  strux::fuzz::WriteFile(seven + "/camera-intrinsics.txt", data, size);
  strux::fuzz::OpenAndRead("7scenes:" + seven);
  return 0;
}
