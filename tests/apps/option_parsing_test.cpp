// apps/option_parsing.hpp: the --frames, --intrinsics and --gravity parsers, without files.
#include "apps/option_parsing.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace strux::apps {
namespace {

/// The message of the std::runtime_error that `f` throws ("" when it does not throw).
template <class F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ParseNumberList, ReadsFiniteNumbersAndNamesTheOptionAndTokenOtherwise) {
  EXPECT_EQ(ParseNumberList("--x", "1,2.5,-3e-1"), (std::vector<double>{1.0, 2.5, -0.3}));
  EXPECT_EQ(ParseNumberList("--x", "7"), (std::vector<double>{7.0}));
  EXPECT_EQ(ErrorOf([] { ParseNumberList("--x", "1,a"); }), "--x '1,a': 'a' is not a number");
  EXPECT_EQ(ErrorOf([] { ParseNumberList("--x", "1,,2"); }), "--x '1,,2': '' is not a number");
  EXPECT_EQ(ErrorOf([] { ParseNumberList("--x", "1,2x"); }), "--x '1,2x': '2x' is not a number");
  EXPECT_NE(ErrorOf([] { ParseNumberList("--x", "nan"); }), "");
  EXPECT_NE(ErrorOf([] { ParseNumberList("--x", "1,inf"); }), "");
}

TEST(ParseGravity, GivesAUnitVectorOfThreeNonZeroNumbers) {
  EXPECT_TRUE(ParseGravity("0,0,-9.81").isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(ParseGravity("3,0,4").isApprox(Eigen::Vector3d(0.6, 0, 0.8)));
  EXPECT_EQ(ErrorOf([] { ParseGravity("1,2"); }), "--gravity '1,2': expected x,y,z");
  EXPECT_EQ(ErrorOf([] { ParseGravity("1,2,3,4"); }), "--gravity '1,2,3,4': expected x,y,z");
  EXPECT_EQ(ErrorOf([] { ParseGravity("0,0,0"); }), "--gravity '0,0,0': zero vector");
  EXPECT_EQ(ErrorOf([] { ParseGravity("0,y,1"); }), "--gravity '0,y,1': 'y' is not a number");
}

TEST(ParseIntrinsics, NeedsExactlyFourNumbers) {
  EXPECT_EQ(ParseIntrinsics("525,526,319.5,239.5"), Eigen::Vector4d(525, 526, 319.5, 239.5));
  EXPECT_EQ(ErrorOf([] { ParseIntrinsics("1,2,3"); }),
            "--intrinsics '1,2,3': expected fx,fy,cx,cy (4 numbers)");
  EXPECT_NE(ErrorOf([] { ParseIntrinsics("1,2,3,4,5"); }).find("--intrinsics"), std::string::npos);
}

TEST(ParseFrameRange, HalfOpenRangesClippedToTheSequence) {
  using R = std::pair<size_t, size_t>;
  EXPECT_EQ(ParseFrameRange("", 10), R(0, 10));
  EXPECT_EQ(ParseFrameRange(":", 10), R(0, 10));
  EXPECT_EQ(ParseFrameRange("2:5", 10), R(2, 5));
  EXPECT_EQ(ParseFrameRange("3:", 10), R(3, 10));
  EXPECT_EQ(ParseFrameRange(":4", 10), R(0, 4));
  EXPECT_EQ(ParseFrameRange("2:100", 10), R(2, 10));
}

TEST(ParseFrameRange, BadTextOrEmptySelectionNamesTheOption) {
  EXPECT_EQ(ErrorOf([] { ParseFrameRange("10:", 10); }),
            "--frames '10:' selects no frame of the 10-frame sequence");
  EXPECT_EQ(ErrorOf([] { ParseFrameRange("5:5", 10); }),
            "--frames '5:5' selects no frame of the 10-frame sequence");
  EXPECT_EQ(ErrorOf([] { ParseFrameRange("3", 10); }),
            "--frames '3': expected A:B (half-open, B optional)");
  EXPECT_EQ(ErrorOf([] { ParseFrameRange("-1:3", 10); }),
            "--frames '-1:3': expected A:B with non-negative integers");
  EXPECT_EQ(ErrorOf([] { ParseFrameRange("a:b", 10); }),
            "--frames 'a:b': expected A:B with non-negative integers");
}

}  // namespace
}  // namespace strux::apps
