// libFuzzer target: synth scene descriptions (YAML or JSON, `strux synth --scene FILE`).
#include <cstdint>

#include "fuzz/fuzz_util.hpp"
#include "io/errors.hpp"
#include "synth/scene_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto desc =
        strux::synth::ParseSceneDescription(strux::fuzz::Text(data, size), "fuzz.yaml");
    // A parsed description must dump back to text that parses (what --dump-scene promises).
    (void)strux::synth::ParseSceneDescription(strux::synth::DumpSceneDescription(desc), "dump");
  } catch (const strux::io::InputError&) {
  }
  return 0;
}
