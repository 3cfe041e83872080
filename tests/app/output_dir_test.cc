#include "daasim/app/output_dir.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_util.h"

namespace daasim::app {
namespace {
namespace fs = std::filesystem;

TEST(StagedOutputDirTest, NothingAppearsUntilCommit) {
  testing::ScratchDir scratch("out");
  const std::string final_dir = scratch / "run";
  {
    StagedOutputDir out(final_dir);
    testing::WriteFile(out.Path("a/b.csv"), "x\n");
    EXPECT_FALSE(fs::exists(final_dir));
  }  // abandoned: staging removed
  EXPECT_FALSE(fs::exists(final_dir));
  EXPECT_EQ(std::distance(fs::directory_iterator(scratch.str()), fs::directory_iterator()), 0);

  StagedOutputDir out(final_dir);
  testing::WriteFile(out.Path("a/b.csv"), "y\n");
  out.Commit();
  EXPECT_EQ(testing::ReadFile(final_dir + "/a/b.csv"), "y\n");
}

TEST(StagedOutputDirTest, CommitReplacesOldOutputWhole) {
  testing::ScratchDir scratch("out");
  const std::string final_dir = scratch / "run";
  fs::create_directories(final_dir);
  testing::WriteFile(final_dir + "/stale.csv", "old");
  StagedOutputDir out(final_dir);
  testing::WriteFile(out.Path("new.csv"), "new");
  out.Commit();
  EXPECT_FALSE(fs::exists(final_dir + "/stale.csv"));
  EXPECT_TRUE(fs::exists(final_dir + "/new.csv"));
}

}  // namespace
}  // namespace daasim::app
