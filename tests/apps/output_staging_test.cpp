// apps/output_staging.hpp: a run's outputs are published together, a failed run changes
// nothing, dead runs are cleaned up (or their commit finished), one run per folder at a time.
#include "apps/output_staging.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;
using strux::testing::Slurp;
using strux::testing::TempDir;
using strux::testing::WriteText;

/// The names in `dir`, sorted (hidden ones too, the lock file excepted).
std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n != ".strux.lock") names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// An earlier run's outputs in `out`: planes.jsonl, components.jsonl and masks/ with one mask.
void WriteEarlierRun(const std::string& out) {
  fs::create_directories(out + "/masks");
  WriteText(out + "/planes.jsonl", "old planes\n");
  WriteText(out + "/components.jsonl", "old components\n");
  WriteText(out + "/masks/000001.png", "old mask");
}

const std::vector<std::string> kKinds{"planes.jsonl", "components.jsonl", "masks"};

TEST(OutputStaging, CommitReplacesWrittenOutputsAndRemovesStaleKinds) {
  TempDir tmp{"apps"};
  const std::string out = tmp.str() + "/out";
  WriteEarlierRun(out);
  WriteText(out + "/notes.txt", "the user's own file");
  OutputStaging staging(out, kKinds);
  ASSERT_EQ(fs::path(staging.dir()).parent_path(), fs::path(out));
  WriteText(staging.dir() + "/planes.jsonl", "new planes\n");
  fs::create_directories(staging.dir() + "/masks");
  WriteText(staging.dir() + "/masks/000002.png", "new mask");
  WriteText(staging.dir() + "/half.jsonl.partial", "an unfinished writer");
  EXPECT_EQ(staging.Final(staging.dir() + "/planes.jsonl"), out + "/planes.jsonl");
  EXPECT_EQ(staging.Final("/elsewhere/x"), "/elsewhere/x");
  EXPECT_EQ(staging.Final(staging.dir()), out);
  EXPECT_EQ(staging.Final(staging.dir() + "x/y"), staging.dir() + "x/y");
  const CommitReport report = staging.Commit();
  EXPECT_EQ(report.written, (std::vector<std::string>{"masks/", "planes.jsonl"}));
  EXPECT_EQ(report.replaced, (std::vector<std::string>{"masks/", "planes.jsonl"}));
  EXPECT_EQ(report.removed, (std::vector<std::string>{"components.jsonl"}));
  EXPECT_EQ(report.Describe(),
            "; replaced the earlier masks/, planes.jsonl; removed the earlier components.jsonl "
            "(not written by this run)");
  // Only this run's outputs (and files that are no output kind) remain; no mixed masks.
  EXPECT_EQ(Names(out), (std::vector<std::string>{"masks", "notes.txt", "planes.jsonl"}));
  EXPECT_EQ(Names(out + "/masks"), (std::vector<std::string>{"000002.png"}));
  EXPECT_EQ(Slurp(out + "/planes.jsonl"), "new planes\n");
}

TEST(OutputStaging, UncommittedRunLeavesTheEarlierOutputsIntact) {
  TempDir tmp{"apps"};
  const std::string out = tmp.str() + "/out";
  WriteEarlierRun(out);
  const std::vector<std::string> before = Names(out);
  {
    OutputStaging staging(out, kKinds);
    WriteText(staging.dir() + "/planes.jsonl", "half of a new run\n");
    fs::create_directories(staging.dir() + "/masks");
    WriteText(staging.dir() + "/masks/000002.png", "new mask");
  }  // the run failed: no Commit
  EXPECT_EQ(Names(out), before);
  EXPECT_EQ(Slurp(out + "/planes.jsonl"), "old planes\n");
  EXPECT_EQ(Names(out + "/masks"), (std::vector<std::string>{"000001.png"}));
}

TEST(OutputStaging, FirstRunReportsNothingReplaced) {
  TempDir tmp{"apps"};
  const std::string out = tmp.str() + "/new/out";
  OutputStaging staging(out, kKinds);
  WriteText(staging.dir() + "/planes.jsonl", "x\n");
  const CommitReport report = staging.Commit();
  EXPECT_TRUE(report.replaced.empty());
  EXPECT_TRUE(report.removed.empty());
  EXPECT_EQ(report.Describe(), "");
  EXPECT_EQ(Names(out), (std::vector<std::string>{"planes.jsonl"}));
}

TEST(OutputStaging, NextRunRemovesTheStagingFolderOfAKilledRun) {
  TempDir tmp{"apps"};
  const std::string out = tmp.str() + "/out";
  WriteEarlierRun(out);
  // A run killed (SIGKILL) while writing: its staging folder and an old-style partial file.
  WriteText(out + "/.strux-staging-999999/planes.jsonl.partial", "half");
  WriteText(out + "/.strux-staging-999999/masks/000002.png", "new mask");
  WriteText(out + "/planes.jsonl.partial", "left by a strux without staging");
  OutputStaging staging(out, kKinds);
  EXPECT_FALSE(fs::exists(out + "/.strux-staging-999999"));
  EXPECT_FALSE(fs::exists(out + "/planes.jsonl.partial"));
  EXPECT_EQ(Slurp(out + "/planes.jsonl"), "old planes\n");
  EXPECT_EQ(Names(out + "/masks"), (std::vector<std::string>{"000001.png"}));
}

TEST(OutputStaging, NextRunFinishesTheCommitOfARunKilledWhileCommitting) {
  TempDir tmp{"apps"};
  const std::string out = tmp.str() + "/out";
  WriteEarlierRun(out);
  // Killed half-way through its commit: planes.jsonl already moved, masks/ not yet, the stale
  // components.jsonl not yet removed.
  const std::string dead = out + "/.strux-staging-999998";
  WriteText(dead + "/.commit", "place masks\nplace planes.jsonl\nremove components.jsonl\n");
  WriteText(dead + "/masks/000002.png", "new mask");
  WriteText(out + "/planes.jsonl", "new planes\n");
  OutputStaging staging(out, kKinds);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_EQ(Slurp(out + "/planes.jsonl"), "new planes\n");
  EXPECT_EQ(Names(out + "/masks"), (std::vector<std::string>{"000002.png"}));
  EXPECT_FALSE(fs::exists(out + "/components.jsonl"));
}

TEST(OutputStaging, SecondRunIntoTheSameFolderIsRefusedNamingIt) {
  TempDir tmp{"apps"};
  const std::string out = tmp.str() + "/out";
  OutputStaging first(out, kKinds);
  try {
    OutputStaging second(out, kKinds);
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), out);
    EXPECT_NE(std::string(e.what()).find("another strux run"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(first.dir()));  // the refused run did not touch the first one's
}

TEST(OutputStaging, BadOutputFoldersNameTheOption) {
  TempDir tmp{"apps"};
  try {
    OutputStaging staging("", kKinds);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--out"), std::string::npos) << e.what();
  }
  const std::string file = tmp.str() + "/a_file";
  WriteText(file, "x");
  try {
    OutputStaging staging(file, kKinds);
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), file);
  }
}

}  // namespace
}  // namespace strux::apps
