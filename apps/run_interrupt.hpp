#pragma once
/// \file run_interrupt.hpp
/// SIGINT / SIGTERM during a run. The handler only records the signal (a lock-free atomic store,
/// async-signal-safe); the run polls it between frames (DatasetSource::Next ends the sequence)
/// and between its steps (ThrowIfInterrupted), and the main thread then unwinds: the staging
/// folder of the run (apps/output_staging.hpp) is removed by its destructor and `strux` exits
/// with 128 + the signal number. A second signal while the first is being handled kills at once
/// (the default action); the staging design keeps that safe, as it does SIGKILL. Apps-internal.

#include <stdexcept>

namespace strux::apps {

/// Thrown on the main thread at the first check after a recorded signal.
class Interrupted : public std::runtime_error {
 public:
  /// `signo`: the recorded signal (SIGINT or SIGTERM).
  explicit Interrupted(int signo);
  int signo() const { return signo_; }  ///< The signal that stopped the run.

 private:
  int signo_;
};

/// Installs the recording handler for SIGINT and SIGTERM (call once, from main, before any
/// thread starts).
void InstallInterruptHandlers();

/// The signal recorded by the handler, 0 when none. Safe from any thread.
int InterruptSignal();

/// Throws Interrupted when a signal has been recorded.
void ThrowIfInterrupted();

/// Records `signo` as the handler does (for tests, and for code that wants to stop a run).
void RequestInterrupt(int signo);

/// Forgets a recorded signal (for tests that run several runs in one process).
void ClearInterrupt();

}  // namespace strux::apps
