/// \file overhead_peer.cpp
/// The C++ peer of python/bench_overhead.py's cold-start measurement: the same work as
/// `import strux; strux.Pipeline(gravity=ds.gravity).process(strux.open_dataset(SPEC)[I])`
/// through the C++ API, in a program of its own (process start, library loading, reading the
/// frame, one ProcessFrame). Prints the components found and the ProcessFrame milliseconds.
///
///   strux-py-overhead-peer SPEC FRAME_INDEX
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "io/dataset.hpp"
#include "strux/pipeline/pipeline.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s KIND:DIR FRAME_INDEX\n", argv[0]);
    return 2;
  }
  try {
    const auto dataset = strux::io::OpenDataset(argv[1]);
    const strux::RgbdFrame frame = dataset->Read(std::strtoul(argv[2], nullptr, 10));
    strux::pipeline::Pipeline pipe({}, strux::semantics::ClassMap::Preset("nyu40"),
                                   dataset->GravityWorld());
    const auto t0 = std::chrono::steady_clock::now();
    const strux::pipeline::FrameResult r = pipe.ProcessFrame(frame, {});
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%zu %.3f\n", r.components.size(), ms);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strux-py-overhead-peer: %s\n", e.what());
    return 1;
  }
  return 0;
}
