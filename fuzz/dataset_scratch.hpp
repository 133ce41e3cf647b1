#pragma once
/// \file dataset_scratch.hpp
/// Dataset folders for the index-file fuzz targets: a scratch folder holding one small valid
/// depth and colour frame, into which a target writes the fuzz input as one index file.

#include <string>

#include "fuzz/fuzz_util.hpp"
#include "io/dataset.hpp"
#include "io/image_io.hpp"

namespace strux::fuzz {

/// A new sub-folder `name` of the scratch folder with d.png (64x48 depth, 1.5 m at scale 5000)
/// and c.png (64x48 colour); made once per name.
inline std::string FrameFolder(const std::string& name) {
  const std::string dir = ScratchDir() + "/" + name;
  if (::access((dir + "/d.png").c_str(), F_OK) == 0) return dir;
  ::mkdir(dir.c_str(), 0700);
  DepthImage d;
  d.depth_scale = 5000.0;
  d.raw = Image<uint16_t>(64, 48, 1, 7500);
  io::WriteDepthPng(dir + "/d.png", d);
  io::WriteColorImage(dir + "/c.png", ColorImage(64, 48, 3, 128));
  return dir;
}

/// Opens `spec` and reads its first frames, as `strux detect` would; InputError is the only
/// exception allowed out.
inline void OpenAndRead(const std::string& spec) {
  try {
    const auto ds = io::OpenDataset(spec);
    for (size_t i = 0; i < ds->size() && i < 3; ++i) {
      try {
        (void)ds->Read(i);
      } catch (const io::BadFrameError&) {
      }
    }
  } catch (const io::InputError&) {
  }
}

}  // namespace strux::fuzz
