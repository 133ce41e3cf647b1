#pragma once
/// \file run_strux.hpp
/// Runs the built `strux` binary from a CLI test, with stdout and stderr captured.

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "tests/io/fixtures.hpp"

namespace strux::testing {

/// Exit code and captured output of one run.
struct RunResult {
  int exit_code = -1;  ///< Exit status (-1: killed by a signal).
  std::string out;     ///< stdout.
  std::string err;     ///< stderr.
};

/// Runs `strux ARGS` with stdout/stderr captured to files in `tmp` (so stderr is not a
/// terminal) and stdin from /dev/null.
inline RunResult RunStrux(const TempDir& tmp, const std::string& args) {
  const std::string out = tmp.str() + "/stdout.txt", err = tmp.str() + "/stderr.txt";
  const std::string cmd = std::string("'") + STRUX_BINARY_DIR + "/bin/strux' " + args + " >'" +
                          out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

}  // namespace strux::testing
