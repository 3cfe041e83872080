#include "daasim/core/output_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "../app/test_util.h"
#include "daasim/core/error.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

size_t CountEntries(const std::string& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// A daasim output with one file, committed.
void WriteOutput(const std::string& final_dir, const std::string& file, const std::string& text) {
  StagedOutputDir out(final_dir);
  testing::WriteFile(out.Path(file), text);
  out.Commit();
}

std::string Refusal(const std::string& final_dir, bool force = false) {
  try {
    StagedOutputDir out(final_dir, force);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

const char* kRefused = "holds files daasim did not write; choose another --out or pass --force";

TEST(StagedOutputDirTest, NothingAppearsUntilCommit) {
  testing::ScratchDir scratch("out");
  const std::string final_dir = scratch / "run";
  {
    StagedOutputDir out(final_dir);
    testing::WriteFile(out.Path("a/b.csv"), "x\n");
    EXPECT_FALSE(fs::exists(final_dir));
  }  // abandoned: staging removed
  EXPECT_FALSE(fs::exists(final_dir));
  EXPECT_EQ(CountEntries(scratch.str()), 0u);

  WriteOutput(final_dir, "a/b.csv", "y\n");
  EXPECT_EQ(testing::ReadFile(final_dir + "/a/b.csv"), "y\n");
  EXPECT_EQ(CountEntries(scratch.str()), 1u);
}

TEST(StagedOutputDirTest, CommitWritesTheMarkerListingEveryEntry) {
  testing::ScratchDir scratch("out");
  StagedOutputDir out(scratch / "run");
  testing::WriteFile(out.Path("a/b.csv"), "x");
  testing::WriteFile(out.Path("top.json"), "{}");
  out.Commit();
  const std::string marker = testing::ReadFile(scratch / "run/.daasim-output");
  EXPECT_THAT(marker, HasSubstr("\na/\na/b.csv\ntop.json\n"));
}

TEST(StagedOutputDirTest, CommitReplacesAnEarlierOutputWhole) {
  testing::ScratchDir scratch("out");
  const std::string final_dir = scratch / "run";
  WriteOutput(final_dir, "stale.csv", "old");
  WriteOutput(final_dir, "new.csv", "new");
  EXPECT_FALSE(fs::exists(final_dir + "/stale.csv"));
  EXPECT_EQ(testing::ReadFile(final_dir + "/new.csv"), "new");
  fs::create_directories(scratch / "empty");
  EXPECT_EQ(Refusal(scratch / "empty"), "(accepted)");
}

TEST(StagedOutputDirTest, RefusesAFolderHoldingFilesDaasimDidNotWrite) {
  testing::ScratchDir scratch("out");
  const std::string mine = scratch / "mine";
  fs::create_directories(mine);
  testing::WriteFile(mine + "/thesis.tex", "years of work");
  EXPECT_EQ(Refusal(mine), mine + ": " + kRefused);
  EXPECT_EQ(Refusal(mine + "/"), mine + ": " + kRefused);
  EXPECT_EQ(testing::ReadFile(mine + "/thesis.tex"), "years of work");
  EXPECT_EQ(CountEntries(scratch.str()), 1u);  // no staging folder made

  // An earlier output with something added to it, or an empty folder added.
  const std::string run = scratch / "run";
  WriteOutput(run, "a/b.csv", "x");
  testing::WriteFile(run + "/a/notes.txt", "mine");
  EXPECT_EQ(Refusal(run), run + ": " + kRefused);
  fs::remove(run + "/a/notes.txt");
  EXPECT_EQ(Refusal(run), "(accepted)");
  fs::create_directories(run + "/photos");
  EXPECT_EQ(Refusal(run), run + ": " + kRefused);
}

TEST(StagedOutputDirTest, ForceReplacesAnything) {
  testing::ScratchDir scratch("out");
  const std::string mine = scratch / "mine";
  fs::create_directories(mine);
  testing::WriteFile(mine + "/thesis.tex", "x");
  StagedOutputDir out(mine, /*force=*/true);
  testing::WriteFile(out.Path("new.csv"), "new");
  out.Commit();
  EXPECT_FALSE(fs::exists(mine + "/thesis.tex"));
  EXPECT_TRUE(fs::exists(mine + "/new.csv"));
}

TEST(StagedOutputDirTest, FilesAppearingDuringTheRunStopTheCommitAndKeepTheOutputs) {
  testing::ScratchDir scratch("out");
  const std::string run = scratch / "run";
  const std::string staged = run + ".partial-" + std::to_string(::getpid());
  {
    StagedOutputDir out(run);
    testing::WriteFile(out.Path("result.csv"), "r");
    fs::create_directories(run);
    testing::WriteFile(run + "/late.txt", "mine");
    try {
      out.Commit();
      FAIL() << "committed over a foreign file";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(run + ": " + kRefused));
      EXPECT_THAT(e.what(), HasSubstr(staged));
    }
  }
  EXPECT_EQ(testing::ReadFile(run + "/late.txt"), "mine");
  EXPECT_EQ(testing::ReadFile(staged + "/result.csv"), "r");
}

TEST(StagedOutputDirTest, RemovesLeftoversOfDeadProcessesOnly) {
  testing::ScratchDir scratch("out");
  long long pid_max = 4194304;
  std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
  const std::string dead = std::to_string(pid_max + 1);
  const std::string live = std::to_string(::getppid());
  const std::string run = scratch / "run";
  for (const std::string& d : {run + ".partial-" + dead, run + ".old-" + dead,
                               run + ".partial-" + live, scratch / "other.partial-" + dead}) {
    fs::create_directories(d + "/maps");
    testing::WriteFile(d + "/maps/x.tiff", "x");
  }
  StagedOutputDir out(run);
  EXPECT_FALSE(fs::exists(run + ".partial-" + dead));
  EXPECT_FALSE(fs::exists(run + ".old-" + dead));
  EXPECT_TRUE(fs::exists(run + ".partial-" + live + "/maps/x.tiff"));
  EXPECT_TRUE(fs::exists(scratch / "other.partial-" + dead));
}

TEST(StagedOutputDirTest, AFileInThePlaceOfTheFolderIsAnError) {
  testing::ScratchDir scratch("out");
  testing::WriteFile(scratch / "f", "x");
  EXPECT_EQ(Refusal(scratch / "f"), scratch / "f" + ": exists and is not a folder");
}

}  // namespace
}  // namespace daasim
