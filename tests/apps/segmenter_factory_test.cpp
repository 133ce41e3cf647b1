// apps/segmenter_factory.hpp: the segmentation options and MakeSegmenter's checks.
#include "apps/segmenter_factory.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "io/errors.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::apps {
namespace {

/// The message of the std::runtime_error that MakeSegmenter(o) throws ("" when it does not).
std::string ErrorOf(const SegmenterOptions& o) {
  try {
    MakeSegmenter(o);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(MakeSegmenter, RejectsAnUnknownNameNamingTheOption) {
  SegmenterOptions o;
  o.segmenter = "bogus";
  EXPECT_EQ(ErrorOf(o), "--segmenter 'bogus': expected onnx, labels or none");
  o.segmenter = "";  // planes only: no segmenter to make
  EXPECT_EQ(ErrorOf(o), "--segmenter '': expected onnx, labels or none");
}

TEST(MakeSegmenter, NoneIsGeometryOnlyWithTheGivenOrNyu40ClassMap) {
  SegmenterOptions o;
  o.segmenter = "none";
  SegmenterSetup s = MakeSegmenter(o);
  EXPECT_EQ(s.segmenter, nullptr);
  EXPECT_EQ(s.class_map, semantics::ClassMap::Preset("nyu40"));
  o.classes = "ade20k";
  s = MakeSegmenter(o);
  EXPECT_EQ(s.segmenter, nullptr);
  EXPECT_EQ(s.class_map, semantics::ClassMap::Preset("ade20k"));
}

TEST(MakeSegmenter, MissingOrContradictoryOptionsAreNamed) {
  SegmenterOptions o;
  o.segmenter = "labels";
  EXPECT_EQ(ErrorOf(o), "--segmenter labels needs --labels DIR");
  o.segmenter = "none";
  o.model = "m.onnx";
  EXPECT_EQ(ErrorOf(o), "--model is only used with --segmenter onnx");
  o.model.clear();
  o.labels_dir = "labels";
  EXPECT_EQ(ErrorOf(o), "--labels is only used with --segmenter labels");
  o = SegmenterOptions{};
  o.segmenter = "onnx";  // without --model, or in a build without the backend
  const std::string e = ErrorOf(o);
  EXPECT_TRUE(e == "--segmenter onnx needs --model MODEL.onnx" ||
              e.find("without the ONNX backend") != std::string::npos)
      << e;
}

TEST(MakeSegmenter, LabelsReadsTheFolderItIsGiven) {
  strux::testing::TempDir tmp{"apps"};
  SegmenterOptions o;
  o.segmenter = "labels";
  o.labels_dir = tmp.Sub("label_pred");
  const SegmenterSetup s = MakeSegmenter(o);
  EXPECT_NE(s.segmenter, nullptr);
  EXPECT_EQ(s.class_map, semantics::ClassMap::Preset("nyu40"));
  o.labels_dir = tmp.str() + "/missing";
  try {
    MakeSegmenter(o);
    ADD_FAILURE() << "no error for a missing label folder";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(o.labels_dir), std::string::npos) << e.what();
  }
}

TEST(AddSegmenterOptions, ParsesEveryOptionAndChecksTheSegmenterName) {
  CLI::App app;
  SegmenterOptions o;
  AddSegmenterOptions(&app, o);
  app.parse(
      "--segmenter labels --labels L --confidence C --instances I --classes nyu40 "
      "--gravity 0,0,-1 --camera-height 1.5 --no-masks --sync",
      false);
  EXPECT_EQ(o.segmenter, "labels");
  EXPECT_EQ(o.labels_dir, "L");
  EXPECT_EQ(o.confidence_dir, "C");
  EXPECT_EQ(o.instances_dir, "I");
  EXPECT_EQ(o.classes, "nyu40");
  EXPECT_EQ(o.gravity, "0,0,-1");
  EXPECT_DOUBLE_EQ(o.camera_height_m, 1.5);
  EXPECT_TRUE(o.no_masks);
  EXPECT_TRUE(o.sync);
  CLI::App bad;
  SegmenterOptions b;
  AddSegmenterOptions(&bad, b);
  EXPECT_THROW(bad.parse("--segmenter bogus", false), CLI::ValidationError);
  EXPECT_THROW(bad.parse("--camera-height -1", false), CLI::ValidationError);
}

}  // namespace
}  // namespace strux::apps
