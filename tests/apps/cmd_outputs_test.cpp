// All-or-nothing outputs of `strux detect` as a process on a `strux synth` sequence: a failed
// run keeps the earlier results, a plain run after a components run removes the components it
// does not write (and says so), SIGKILL at random moments leaves no half-written file under a
// final name, SIGTERM removes the run's staging folder and exits 143, and a bad label,
// confidence or instance image only skips its frame.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "tests/apps/run_strux.hpp"
#include "tests/io/fixtures.hpp"

namespace strux {
namespace {

namespace fs = std::filesystem;
using strux::testing::RunResult;
using strux::testing::RunStrux;
using strux::testing::Slurp;
using strux::testing::TempDir;
using strux::testing::WriteText;

constexpr int kFrames = 240;

/// The files under `out` (relative path -> content), the lock file and staging folders
/// excepted; JSON-lines files without their timing keys, so two runs compare equal.
std::map<std::string, std::string> Outputs(const std::string& out) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const std::string rel = fs::relative(e.path(), out).string();
    if (rel == ".strux.lock" || rel.rfind(".strux-staging-", 0) == 0 || e.is_directory()) continue;
    std::string content = Slurp(e.path().string());
    if (e.path().extension() == ".jsonl") {
      std::string stripped;
      std::istringstream in(content);
      for (std::string line; std::getline(in, line);) {
        nlohmann::json j = nlohmann::json::parse(line);  // a half line would throw
        for (const char* k : {"time_ms", "segment_ms", "stage_ms"}) j.erase(k);
        stripped += j.dump() + "\n";
      }
      content = stripped;
    }
    files[rel] = content;
  }
  return files;
}

/// The staging folders left in `out`.
std::vector<std::string> StagingFolders(const std::string& out) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind(".strux-staging-", 0) == 0) v.push_back(e.path());
  return v;
}

/// Starts `strux ARGS` (no shell; output to files in `tmp`) and returns its pid.
pid_t StartStrux(const TempDir& tmp, const std::vector<std::string>& args) {
  const std::string bin = std::string(STRUX_BINARY_DIR) + "/bin/strux";
  std::vector<std::string> all{bin};
  all.insert(all.end(), args.begin(), args.end());
  const std::string log = tmp.str() + "/spawned.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for `pid`: its exit code, or -signal when a signal killed it.
int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

class OutputsCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<TempDir>("apps");
    seq_ = tmp_->str() + "/seq";
    const RunResult r = RunStrux(*tmp_, "synth --preset room --frames " + std::to_string(kFrames) +
                                            " --width 160 --height 120 --quiet --out " + seq_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { tmp_.reset(); }

  void SetUp() override {
    ASSERT_TRUE(fs::exists(seq_ + "/label_pred")) << "strux synth wrote no sequence";
    out_ = tmp_->str() + "/out_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  }
  void TearDown() override { fs::remove_all(out_); }

  /// The frame indices of out_/components.jsonl, in order.
  std::vector<size_t> ComponentFrames() const {
    std::vector<size_t> frames;
    std::ifstream in(out_ + "/components.jsonl");
    for (std::string line; std::getline(in, line);)
      frames.push_back(nlohmann::json::parse(line)["frame"].get<size_t>());
    return frames;
  }

  /// The components run, as a command line.
  std::vector<std::string> LabelsArgs() const {
    return {"detect",       "--dataset",         "tum:" + seq_, "--out",    out_,
            "--quiet",      "--segmenter",       "labels",      "--labels", seq_ + "/label_pred",
            "--confidence", seq_ + "/confidence"};
  }
  std::string Joined(const std::vector<std::string>& args) const {
    std::string s;
    for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
    return s;
  }

  static std::unique_ptr<TempDir> tmp_;
  static std::string seq_;
  std::string out_;
};

std::unique_ptr<TempDir> OutputsCommand::tmp_;
std::string OutputsCommand::seq_;

TEST_F(OutputsCommand, FailedRunAfterASuccessfulOneKeepsTheEarlierOutputs) {
  ASSERT_EQ(RunStrux(*tmp_, Joined(LabelsArgs())).exit_code, 0);
  const auto before = Outputs(out_);
  ASSERT_TRUE(before.count("components.jsonl") && before.count("masks/000000.png"));
  // Every frame fails (implausible depth scale): nothing is published, nothing removed.
  const RunResult r = RunStrux(*tmp_, Joined(LabelsArgs()) + " --depth-scale 100");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(Outputs(out_), before);
  EXPECT_TRUE(StagingFolders(out_).empty());
  // Nor does a failing planes-only run remove the components of the earlier run.
  EXPECT_NE(
      RunStrux(*tmp_, "detect --dataset tum:" + seq_ + " --out " + out_ + " --depth-scale 100")
          .exit_code,
      0);
  EXPECT_EQ(Outputs(out_), before);
}

TEST_F(OutputsCommand, PlainRunAfterAComponentsRunRemovesWhatItDoesNotWriteAndSaysSo) {
  ASSERT_EQ(RunStrux(*tmp_, Joined(LabelsArgs())).exit_code, 0);
  const RunResult r = RunStrux(*tmp_, "detect --dataset tum:" + seq_ + " --out " + out_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("replaced the earlier planes.jsonl"), std::string::npos) << r.out;
  for (const char* gone : {"components.jsonl", "masks/", "pipeline_config.yaml"})
    EXPECT_NE(r.out.find(gone, r.out.find("removed the earlier")), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out_ + "/components.jsonl"));
  EXPECT_FALSE(fs::exists(out_ + "/masks"));
  EXPECT_FALSE(fs::exists(out_ + "/pipeline_config.yaml"));
  EXPECT_TRUE(fs::exists(out_ + "/planes.jsonl"));
  EXPECT_TRUE(fs::exists(out_ + "/detect_config.yaml"));
}

TEST_F(OutputsCommand, KilledRunsLeaveTheEarlierResultsAndNoHalfFile) {
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(RunStrux(*tmp_, Joined(LabelsArgs())).exit_code, 0);
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const auto before = Outputs(out_);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> moment(0.0, run_ms);
  for (int kill = 0; kill < 3; ++kill) {
    const pid_t pid = StartStrux(*tmp_, LabelsArgs());
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(moment(rng)));
    ::kill(pid, SIGKILL);
    Wait(pid);
    // Killed during its commit (a manifest in its staging folder): the next run finishes it.
    for (const std::string& s : StagingFolders(out_)) {
      if (fs::exists(s + "/.commit"))
        RunStrux(*tmp_, "detect --dataset tum:" + seq_ + " --out " + out_ + " --depth-scale 100");
    }
    // Every file under a final name is whole (Outputs parses every JSON line) and the same as
    // the earlier run's, or the same as a complete new run's (they are equal without times).
    EXPECT_EQ(Outputs(out_), before) << "kill " << kill;
    for (const auto& [rel, content] : Outputs(out_))
      EXPECT_EQ(rel.find(".partial"), std::string::npos) << rel;
  }
  // The next run removes what the killed ones left.
  ASSERT_EQ(RunStrux(*tmp_, Joined(LabelsArgs())).exit_code, 0);
  EXPECT_TRUE(StagingFolders(out_).empty());
  EXPECT_EQ(Outputs(out_), before);
}

TEST_F(OutputsCommand, TerminatedRunRemovesItsStagingFolderAndExits143) {
  ASSERT_EQ(RunStrux(*tmp_, Joined(LabelsArgs())).exit_code, 0);
  const auto before = Outputs(out_);
  const pid_t pid = StartStrux(*tmp_, LabelsArgs());
  const std::string masks = out_ + "/.strux-staging-" + std::to_string(pid) + "/masks";
  // Wait until the run is writing (its first mask is in its staging folder), then stop it.
  for (int i = 0; i < 12000 && !(fs::exists(masks) && !fs::is_empty(masks)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 128 + SIGTERM) << Slurp(tmp_->str() + "/spawned.txt");
  EXPECT_NE(Slurp(tmp_->str() + "/spawned.txt").find("interrupted by SIGTERM"), std::string::npos);
  EXPECT_TRUE(StagingFolders(out_).empty());
  EXPECT_EQ(Outputs(out_), before);
}

TEST_F(OutputsCommand, BadLabelConfidenceAndInstanceImagesSkipOnlyTheirFrames) {
  // Copies of the label folders with one corrupt image each, in the middle of the sequence.
  const std::string bad = tmp_->str() + "/bad";
  fs::create_directories(bad);
  for (const char* sub : {"label_pred", "confidence", "instance"})
    fs::copy(seq_ + "/" + sub, bad + "/" + sub, fs::copy_options::recursive);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(bad + "/label_pred"))
    names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), static_cast<size_t>(kFrames));
  const std::string label = bad + "/label_pred/" + names[3];
  const std::string confidence = bad + "/confidence/" + names[5];
  const std::string instance = bad + "/instance/" + names[7];
  WriteText(label, "not a png");
  WriteText(confidence, "not a png");
  fs::remove(instance);
  // A clean run first: the sequence has bad depth frames of its own (too close to a wall).
  ASSERT_EQ(
      RunStrux(*tmp_, "detect --dataset tum:" + seq_ + " --out " + out_ +
                          " --segmenter labels --labels " + seq_ + "/label_pred --confidence " +
                          seq_ + "/confidence --instances " + seq_ + "/instance")
          .exit_code,
      0);
  const std::vector<size_t> clean = ComponentFrames();
  for (const char* mode : {"", " --sync"}) {
    const RunResult r =
        RunStrux(*tmp_, "detect --dataset tum:" + seq_ + " --out " + out_ +
                            " --segmenter labels --labels " + bad + "/label_pred --confidence " +
                            bad + "/confidence --instances " + bad + "/instance" + mode);
    ASSERT_EQ(r.exit_code, 0) << mode << r.err;
    EXPECT_NE(r.err.find("skipping frame 3: " + label), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("skipping frame 5: " + confidence), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("skipping frame 7: " + instance), std::string::npos) << r.err;
    // Exactly the frames with a bad image are missing from a clean run's output.
    const std::vector<size_t> now = ComponentFrames();
    std::vector<size_t> missing;
    std::set_difference(clean.begin(), clean.end(), now.begin(), now.end(),
                        std::back_inserter(missing));
    EXPECT_EQ(missing, (std::vector<size_t>{3, 5, 7})) << mode;
  }
}

TEST_F(OutputsCommand, SynthIntoAnEarlierSequenceReplacesItWhole) {
  const std::string dir = out_ + "/seq";
  const std::string base = "synth --preset room --width 80 --height 60 --quiet --out " + dir;
  ASSERT_EQ(RunStrux(*tmp_, base + " --frames 12").exit_code, 0);
  ASSERT_EQ(RunStrux(*tmp_, base + " --frames 5 --no-seg").exit_code, 0);
  size_t depth = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir + "/depth")) ++depth;
  EXPECT_EQ(depth, 5u);  // no frame of the longer earlier sequence left among the new ones
  EXPECT_FALSE(fs::exists(dir + "/label_pred"));  // --no-seg: the earlier seg images are gone
  EXPECT_TRUE(StagingFolders(dir).empty());
}

}  // namespace
}  // namespace strux
