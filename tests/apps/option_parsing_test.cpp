// apps/option_parsing.hpp: the --frames, --intrinsics and --gravity parsers, without files.
#include "apps/option_parsing.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tests/apps/run_strux.hpp"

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

TEST(ParseFrameRange, OverflowingIndexNamesTheOption) {
  const std::string big = "99999999999999999999999";
  const std::string e = ErrorOf([&] { ParseFrameRange(big + ":", 10); });
  EXPECT_EQ(e.rfind("--frames '" + big + ":': '" + big + "' is too large", 0), 0u) << e;
  EXPECT_EQ(ErrorOf([&] { ParseFrameRange(":" + big, 10); }).find("stoull"), std::string::npos);
}

TEST(ParseIntrinsics, RejectsFocalLengthsAndPrincipalPointsNoCameraHas) {
  EXPECT_EQ(ErrorOf([] { ParseIntrinsics("-525,525,319.5,239.5"); }),
            "--intrinsics '-525,525,319.5,239.5': fx must be a focal length of at least 1 pixel, "
            "got -525");
  EXPECT_EQ(ErrorOf([] { ParseIntrinsics("525,0.01,319.5,239.5"); }),
            "--intrinsics '525,0.01,319.5,239.5': fy must be a focal length of at least 1 pixel, "
            "got 0.01");
  EXPECT_EQ(ErrorOf([] { ParseIntrinsics("525,525,-3,239.5"); }),
            "--intrinsics '525,525,-3,239.5': cx must be >= 0 (a pixel coordinate), got -3");
}

/// The error CLI11 reports for `args` given to a command with the dataset options.
std::string CliError(std::vector<std::string> args) {
  CLI::App app;
  DatasetCliOptions o;
  AddDatasetOptions(&app, o);
  args.insert(args.begin(), {"strux", "--dataset", "tum:x"});
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetOptions, StrideAndDepthScaleMessagesSayWhatIsExpected) {
  EXPECT_EQ(CliError({"--stride", "0"}), "--stride: must be an integer in 1..1000000 (got '0')");
  EXPECT_EQ(CliError({"--stride", "-3"}), "--stride: must be an integer in 1..1000000 (got '-3')");
  EXPECT_EQ(CliError({"--stride", "2000000"}),
            "--stride: must be an integer in 1..1000000 (got '2000000')");
  EXPECT_EQ(CliError({"--stride", "99999999999999999999"}),
            "--stride: must be an integer in 1..1000000 (got '99999999999999999999')");
  EXPECT_EQ(CliError({"--stride", "5"}), "");
  EXPECT_EQ(CliError({"--depth-scale", "0"}),
            "--depth-scale: must be a finite number > 0 (got '0')");
  EXPECT_EQ(CliError({"--depth-scale", "nan"}),
            "--depth-scale: must be a finite number > 0 (got 'nan')");
  EXPECT_EQ(CliError({"--depth-scale", "5000"}), "");
  for (const auto& bad : {"0", "-1", "1e400"}) {
    EXPECT_EQ(CliError({"--depth-scale", bad}).find("309"), std::string::npos);
    EXPECT_EQ(CliError({"--depth-scale", bad}).find("1797693"), std::string::npos);
  }
}

TEST(DatasetOptions, CameraHeightStyleCheckRejectsNanAndNegative) {
  CLI::App app;
  double h = 0;
  app.add_option("--camera-height", h)->check(FiniteAbove(0.0));
  for (const char* bad : {"nan", "-1.5", "inf", "0"}) {
    const char* argv[] = {"strux", "--camera-height", bad};
    try {
      app.parse(3, argv);
      ADD_FAILURE() << bad << " accepted";
    } catch (const CLI::ParseError& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string("--camera-height: must be a finite number > 0 (got '") + bad + "')");
    }
  }
}

TEST(SelectFrames, AbsurdStrideSetInCodeIsRejectedToo) {
  DatasetCliOptions o;
  o.stride = 0;
  EXPECT_EQ(ErrorOf([&] { SelectFrames(o, 10); }),
            "--stride must be an integer in 1..1000000 (got 0)");
  o.stride = 3;
  EXPECT_EQ(SelectFrames(o, 10), (std::vector<size_t>{0, 3, 6, 9}));
}

// --- The same checks through the built binary: exit status non-zero, the option named.

TEST(StruxCli, AbsurdOptionsAreRejectedWithTheOptionNamed) {
  strux::testing::TempDir tmp;
  const std::string seq = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(seq, 3);
  const std::string out = tmp.str() + "/out";
  auto run = [&](const std::string& args) { return strux::testing::RunStrux(tmp, args); };
  auto r = run("synth --preset room --frames 1 --width 100000 --height 100000 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--width"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("100000"), std::string::npos) << r.err;
  r = run("detect --dataset tum:" + seq + " --out " + out + " --stride 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--stride: must be an integer in 1..1000000 (got '0')"), std::string::npos)
      << r.err;
  r = run("detect --dataset tum:" + seq + " --out " + out + " --depth-scale 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--depth-scale: must be a finite number > 0 (got '0')"), std::string::npos)
      << r.err;
  r = run("detect --dataset tum:" + seq + " --out " + out + " --frames 99999999999999999999999:");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("is too large"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stoull"), std::string::npos) << r.err;
}

TEST(StruxCli, FifoAndLyingFramesAreSkippedNotWaitedFor) {
  strux::testing::TempDir tmp;
  const std::string seq = tmp.Sub("seq");
  strux::testing::WriteSimpleTum(seq, 4);
  // Frame 0 claims 65536x65536 in a tiny file; frame 2 is a FIFO no one writes to.
  const std::string f0 = seq + "/depth/" + strux::testing::Stamp(1.0) + ".png";
  std::vector<uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", strux::testing::DepthMat(5000, 4, 4), png));
  for (int k = 0; k < 4; ++k) png[16 + k] = png[20 + k] = k == 1 ? 1 : 0;  // 65536 = 0x00010000
  std::ofstream(f0, std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  const std::string f2 = seq + "/depth/" + strux::testing::Stamp(1.0 + 2.0 / 30.0) + ".png";
  std::filesystem::remove(f2);
  ASSERT_EQ(::mkfifo(f2.c_str(), 0600), 0);
  const auto r = strux::testing::RunStrux(
      tmp, "detect --dataset tum:" + seq + " --out " + tmp.str() + "/out --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(f0), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("65536x65536"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(f2), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace strux::apps
