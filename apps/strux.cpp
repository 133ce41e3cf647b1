/// strux: building components (walls, floors) from RGB-D data. Subcommands in apps/cmd_*.cpp.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/commands.hpp"
#include "apps/run_interrupt.hpp"

int main(int argc, char** argv) {
  CLI::App app{"strux: finds walls and floors in RGB-D data and builds them into a map"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "strux 0.1.0");
#ifdef STRUX_HAS_CMD_DETECT
  strux::apps::RegisterDetect(app);
#endif
#ifdef STRUX_HAS_CMD_SYNTH
  strux::apps::RegisterSynth(app);
#endif
#ifdef STRUX_HAS_CMD_DEMO
  strux::apps::RegisterDemo(app);
#endif
#ifdef STRUX_HAS_CMD_MAP
  strux::apps::RegisterMap(app);
#endif
#ifdef STRUX_HAS_CMD_SLAM
  strux::apps::RegisterSlam(app);
#endif
#ifdef STRUX_HAS_CMD_EVAL
  strux::apps::RegisterEval(app);
#endif
  // SIGINT / SIGTERM only set a flag; the run stops at its next check and unwinds, which
  // removes its staging folder (apps/output_staging.hpp): the output folder keeps its earlier
  // results. The exit status is then 128 + the signal number, as a shell reports it.
  strux::apps::InstallInterruptHandlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const strux::apps::Interrupted& e) {
    std::fprintf(stderr, "\nstrux: %s: stopped; this run's partial outputs were removed\n",
                 e.what());
    return 128 + e.signo();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strux: error: %s\n", e.what());
    return 1;
  }
  // A signal after the last check: the run completed and published its outputs.
  if (const int signo = strux::apps::InterruptSignal(); signo != 0) return 128 + signo;
  return 0;
}
