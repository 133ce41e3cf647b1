/// \file run_interrupt.cpp
/// The recording SIGINT / SIGTERM handler and its polls.
#include "apps/run_interrupt.hpp"

#include <signal.h>
#include <string.h>

#include <atomic>
#include <string>

namespace strux::apps {
namespace {

// Lock-free, so storing from a signal handler is async-signal-safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void RecordSignal(int signo) {
  int expected = 0;
  if (!g_signal.compare_exchange_strong(expected, signo)) {
    // A second signal: the user insists. Die now with the default action (only
    // async-signal-safe calls); the staging design leaves the earlier outputs intact.
    ::signal(signo, SIG_DFL);
    ::raise(signo);
  }
}

}  // namespace

Interrupted::Interrupted(int signo)
    : std::runtime_error(std::string("interrupted by ") + (signo == SIGINT ? "SIGINT"
                                                           : signo == SIGTERM
                                                               ? "SIGTERM"
                                                               : ::strsignal(signo))),
      signo_(signo) {}

void InstallInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = RecordSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // reads and writes in progress carry on; the run polls the flag
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

int InterruptSignal() { return g_signal.load(); }

void ThrowIfInterrupted() {
  if (const int signo = g_signal.load(); signo != 0) throw Interrupted(signo);
}

void RequestInterrupt(int signo) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, signo);
}

void ClearInterrupt() { g_signal.store(0); }

}  // namespace strux::apps
