// libFuzzer target: label / instance / mask image decoding (8- or 16-bit single-channel ids).
#include <cstdint>

#include "io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  strux::io::ImageLimits limits;
  limits.max_pixels = 4096 * 4096;
  try {
    (void)strux::io::DecodeLabelImage(data, size, "fuzz-label.png", limits);
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
