// libFuzzer target: ONNX model descriptions (MODEL.yaml next to MODEL.onnx).
#include <cstdint>

#include "backends/onnx/onnx_segmenter.hpp"
#include "fuzz/fuzz_util.hpp"
#include "io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)strux::onnx::ParseOnnxModelConfig(strux::fuzz::Text(data, size), "fuzz-model.yaml");
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
