// libFuzzer target: colour image decoding (PNG via libpng, JPEG/PPM/... via OpenCV) to RGB8,
// also with a resize to another size as the ScanNet reader does.
#include <cstdint>

#include "io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  strux::io::ImageLimits limits;
  limits.max_pixels = 2048 * 2048;
  try {
    const int w = size > 0 && (data[size - 1] & 1) ? 32 : 0;
    (void)strux::io::DecodeColorImage(data, size, "fuzz-color", w, w ? 24 : 0, limits);
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
