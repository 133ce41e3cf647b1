// libFuzzer target: TUM association lists. The input becomes associations.txt of a TUM folder
// holding one valid frame (d.png, c.png); the folder is opened and its first frames read.
#include <cstdint>

#include "fuzz/dataset_scratch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = strux::fuzz::FrameFolder("assoc");
  strux::fuzz::WriteFile(dir + "/associations.txt", data, size);
  strux::fuzz::OpenAndRead("tum:" + dir);
  return 0;
}
