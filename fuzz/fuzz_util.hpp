#pragma once
/// \file fuzz_util.hpp
/// Helpers shared by the libFuzzer targets: a scratch folder for parsers that read a dataset
/// folder, and the one rule all targets check (errors are io::InputError, nothing else escapes).

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace strux::fuzz {

/// A scratch folder made once per fuzzing process under $TMPDIR (default /tmp); scripts/fuzz.sh
/// points TMPDIR into build-fuzz and removes it after the runs.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string tmpl =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/strux-fuzz-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
    return tmpl;
  }();
  return dir;
}

/// Writes `size` bytes at `data` to `path` (truncating it); aborts when that fails, which is a
/// broken fuzzing setup, not a finding.
inline void WriteFile(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  WriteFile(path, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace strux::fuzz
