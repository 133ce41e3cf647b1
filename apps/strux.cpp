/// strux: building components (walls, floors) from RGB-D data. Subcommands in apps/cmd_*.cpp.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/commands.hpp"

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strux: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
