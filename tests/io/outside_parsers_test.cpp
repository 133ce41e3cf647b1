// Parsers of outside input that live beside io/ (issue 12): the ONNX model YAML, the
// components.jsonl records of `strux eval frames` and synth scene descriptions. Each error names
// the file (and line) and says what was expected and what was found; none is a raw library
// message (std::bad_alloc, json type_error) without a file.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/errors.hpp"
#ifdef STRUX_HAS_ONNX_BACKEND
#include "backends/onnx/onnx_segmenter.hpp"
#endif
#ifdef STRUX_HAS_EVAL
#include "eval/synth_eval.hpp"
#endif
#include "synth/scene_io.hpp"

namespace strux {
namespace {

/// The InputError `fn` throws, checked to name `path` and to hold every `parts`.
template <class F>
void ExpectInputError(F&& fn, const std::string& path, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no exception";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << p << " not in " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

#ifdef STRUX_HAS_ONNX_BACKEND
TEST(ModelYaml, HugeInputSizeIsAClearError) {
  const std::string base = "num_classes: 150\ninput_height: 512\n";
  EXPECT_EQ(onnx::ParseOnnxModelConfig(base + "input_width: 640\n", "m.yaml").input_width, 640);
  ExpectInputError([&] { onnx::ParseOnnxModelConfig(base + "input_width: 1000000\n", "m.yaml"); },
                   "m.yaml", {"input_width and input_height must be in 1..8192", "1000000x512"});
  ExpectInputError(
      [&] { onnx::ParseOnnxModelConfig(base + "input_width: 99999999999\n", "m.yaml"); }, "m.yaml",
      {"line 3", "key 'input_width': expected an integer, got '99999999999'"});
  ExpectInputError([&] { onnx::ParseOnnxModelConfig(base + "num_classes: 3\n", "m.yaml"); },
                   "m.yaml", {"line 3", "duplicate key 'num_classes'"});
  ExpectInputError([&] { onnx::ParseOnnxModelConfig(base + "std: [1, 0, 1]\n", "m.yaml"); },
                   "m.yaml", {"std values must be finite and > 0"});
}
#endif

#ifdef STRUX_HAS_EVAL
TEST(ComponentsJsonl, TypeErrorsNameFileAndLine) {
  const std::string where = "out/components.jsonl:7";
  const auto rec = eval::ParseComponentsLine(
      R"({"frame": 3, "components": [{"id": 0, "label": "wall", "normal": [0, 0, -2], "d": 1}]})",
      where);
  EXPECT_EQ(rec.frame, 3u);
  ASSERT_EQ(rec.detections.size(), 1u);
  EXPECT_EQ(rec.detections[0].mask_id, 1);
  EXPECT_DOUBLE_EQ(rec.detections[0].plane_cam.normal.z(), -1.0);
  ExpectInputError([&] { eval::ParseComponentsLine(R"({"frame": "3", "components": []})", where); },
                   where, {"'frame' must be a non-negative integer", "\"3\""});
  ExpectInputError([&] { eval::ParseComponentsLine(R"({"frame": -1, "components": []})", where); },
                   where, {"'frame' must be a non-negative integer"});
  ExpectInputError(
      [&] {
        eval::ParseComponentsLine(
            R"({"frame": 0, "components": [{"id": 0, "label": 5, "normal": [0, 0, 1], "d": 1}]})",
            where);
      },
      where, {"malformed record", "type_error"});
  ExpectInputError([&] { eval::ParseComponentsLine("{\"frame\": 0, \"comp", where); }, where,
                   {"malformed record"});
  ExpectInputError(
      [&] {
        eval::ParseComponentsLine(
            R"({"frame": 0, "components": [{"id": 0, "label": "wall", "normal": [0, 0, 0], "d": 1}]})",
            where);
      },
      where, {"zero or non-finite normal"});
}
#endif

TEST(SceneDescription, NonUtf8NamesAndDuplicateKeysAreErrors) {
  const std::string room =
      "rooms:\n  - {name: a, type: room, floor: [[0, 0], [4, 0], [4, 3], [0, 3]]}\n";
  EXPECT_NO_THROW(synth::ParseSceneDescription("name: caf\xc3\xa9\n" + room, "s.yaml"));
  ExpectInputError([&] { synth::ParseSceneDescription("name: caf\xe9\n" + room, "s.yaml"); },
                   "s.yaml", {"line 1", "name must be UTF-8 text"});
  ExpectInputError([&] { synth::ParseSceneDescription("name: a\nname: b\n" + room, "s.yaml"); },
                   "s.yaml", {"line 2", "duplicate key 'name'"});
}

// fuzz_scene's finding: a huge `segments` was cast to int (undefined behaviour) before the range
// check; now whole numbers are range-checked first, with the line.
TEST(SceneDescription, HugeOrFractionalCountsAreErrors) {
  const std::string room =
      "rooms:\n  - {name: a, type: room, floor: [[0, 0], [4, 0], [4, 3], [0, 3]]}\n";
  const std::string arc = "walls:\n  - arc: {center: [2, 1.5], radius_m: 1, segments: ";
  EXPECT_NO_THROW(synth::ParseSceneDescription(room + arc + "12}\n", "s.yaml"));
  ExpectInputError([&] { synth::ParseSceneDescription(room + arc + "2e83}\n", "s.yaml"); },
                   "s.yaml", {"line 4", "segments must be a whole number in 2..512"});
  ExpectInputError([&] { synth::ParseSceneDescription(room + arc + "7.5}\n", "s.yaml"); }, "s.yaml",
                   {"whole number", "7.5"});
  ExpectInputError([&] { synth::ParseSceneDescription("seed: -1\n" + room, "s.yaml"); }, "s.yaml",
                   {"line 1", "seed must be a whole number"});
}

}  // namespace
}  // namespace strux
