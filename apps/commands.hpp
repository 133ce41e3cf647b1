#pragma once
/// \file commands.hpp
/// Subcommands of the `strux` tool. Each Register* adds one subcommand to the app; the
/// subcommand's callback runs it and throws on failure (main turns that into a non-zero exit).

#include <CLI/CLI.hpp>

namespace strux::apps {

void RegisterDetect(CLI::App& app);  ///< strux detect: planes (and components) per frame.
void RegisterSynth(CLI::App& app);   ///< strux synth: render a synthetic sequence.
void RegisterDemo(CLI::App& app);    ///< strux demo: the whole pipeline on a built-in sample.
void RegisterEval(CLI::App& app);    ///< strux eval: metrics against ground truth.
void RegisterMap(CLI::App& app);     ///< strux map: the building map and its scene graph.
void RegisterSlam(CLI::App& app);    ///< strux slam: RGB-D SLAM with building constraints.

}  // namespace strux::apps
