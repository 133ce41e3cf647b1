// libFuzzer target: components.jsonl records as `strux eval frames` reads them, line by line.
#include <cstdint>
#include <sstream>

#include "eval/synth_eval.hpp"
#include "fuzz/fuzz_util.hpp"
#include "io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(strux::fuzz::Text(data, size));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    try {
      (void)strux::eval::ParseComponentsLine(line, "components.jsonl:" + std::to_string(++n));
    } catch (const strux::io::InputError&) {
    }
  }
  return 0;
}
