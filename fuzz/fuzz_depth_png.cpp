// libFuzzer target: depth image decoding (PNG via libpng, other formats via OpenCV) with the
// header size limits, then the plausibility check the dataset readers run on every frame.
#include <cstdint>

#include "io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  strux::io::ImageLimits limits;
  limits.max_pixels = 4096 * 4096;  // Below the -rss_limit_mb of scripts/fuzz.sh.
  try {
    const strux::DepthImage d = strux::io::DecodeDepthImage(data, size, "fuzz.png", 1000.0, limits);
    strux::io::CheckDepthPlausible(d, "fuzz.png");
  } catch (const strux::io::InputError&) {
    // A clear error naming the input: the expected outcome for most inputs.
  }
  return 0;
}
