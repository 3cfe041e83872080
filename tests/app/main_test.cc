// daasim's exit status through the binary: 2 for input the user can fix (including a
// path the filesystem refuses), 1 only for internal errors.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "test_util.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunCommand;
namespace fs = std::filesystem;

const std::string kExe = DAASIM_EXE;
const std::string kLibrary = std::string(DAASIM_SOURCE_DIR) + "/scenarios/library/";

TEST(MainTest, AFilesystemErrorOnTheUsersPathIsBadInputNamingThePath) {
  testing::ScratchDir dir("main");
  fs::create_symlink("loop", dir / "loop");  // a symbolic link to itself
  testing::WriteFile(dir / "s.yaml",
                     "name: s\nbase: " + kLibrary + "jitter_study_low.yaml\nrepetitions: 1\n");
  const auto r =
      RunCommand(kExe + " sweep " + dir / "s.yaml" + " --quiet --out " + dir / "loop/out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("daasim: error: " + dir / "loop/out"));
  EXPECT_THAT(r.output, HasSubstr("Too many levels of symbolic links"));
  EXPECT_THAT(r.output, Not(HasSubstr("internal error")));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(MainTest, BadInputIsExitTwoAndUnknownCommandsSuggest) {
  const auto r = RunCommand(kExe + " rnu");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("daasim: error: daasim: unknown command"));
}

}  // namespace
}  // namespace daasim
