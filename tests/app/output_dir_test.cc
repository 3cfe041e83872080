// The --out rules end to end, through the daasim binary: a folder holding files daasim
// did not write is refused before any work (--force overrides), an earlier daasim output
// is replaced, a killed run's staging folder is removed by the next run, and the plots
// get the folder's name verbatim (no shell in between).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
using testing::RunCommand;
namespace fs = std::filesystem;

const std::string kExe = DAASIM_EXE;
const std::string kRefused =
    "holds files daasim did not write; choose another --out or pass --force";

// The commands that stage an output folder, each small and quick, `--out` last.
const std::vector<std::string> kCommands = {
    " run --quiet --no-plots --max-frames 2 --out ",
    " detect --synthetic --quiet --frames 3 --out ",
    " export --quiet --max-frames 2 --out ",
};

TEST(OutputFolderTest, AFolderWithTheUsersFilesIsRefusedAndKept) {
  for (const std::string& cmd : kCommands) {
    testing::ScratchDir dir("outrule");
    const std::string mine = dir / "mine";
    fs::create_directories(mine + "/sub");
    testing::WriteFile(mine + "/sub/thesis.tex", "years of work");
    const auto r = RunCommand(kExe + cmd + mine);
    EXPECT_EQ(r.exit_code, 2) << cmd << r.output;
    EXPECT_EQ(r.output, "daasim: error: " + mine + ": " + kRefused + "\n") << cmd;
    EXPECT_EQ(testing::ReadFile(mine + "/sub/thesis.tex"), "years of work") << cmd;
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.str()), fs::directory_iterator()), 1)
        << cmd << ": a staging folder was left";

    const auto forced = RunCommand(kExe + cmd + mine + " --force");
    EXPECT_EQ(forced.exit_code, 0) << cmd << forced.output;
    EXPECT_FALSE(fs::exists(mine + "/sub/thesis.tex")) << cmd;
    EXPECT_TRUE(fs::exists(mine + "/.daasim-output")) << cmd;
  }
}

TEST(OutputFolderTest, TheRefusalComesBeforeAnyFrameIsMade) {
  testing::ScratchDir dir("outrule");
  fs::create_directories(dir / "mine");
  testing::WriteFile(dir / "mine/notes.txt", "x");
  // The whole default engagement (hundreds of 1024x768 frames) would take minutes.
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = RunCommand(kExe + " run --quiet --out " + dir / "mine");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(kRefused));
  EXPECT_LT(s, 20.0);
}

TEST(OutputFolderTest, AnEarlierOutputIsReplacedWithoutForce) {
  for (const std::string& cmd : kCommands) {
    testing::ScratchDir dir("outrule");
    const std::string out = dir / "out";
    ASSERT_EQ(RunCommand(kExe + cmd + out).exit_code, 0) << cmd;
    const auto again = RunCommand(kExe + cmd + out);
    EXPECT_EQ(again.exit_code, 0) << cmd << again.output;
  }
}

TEST(OutputFolderTest, AKilledRunsStagingFolderIsRemovedByTheNext) {
  testing::ScratchDir dir("outrule");
  long long pid_max = 4194304;
  std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
  const std::string stale = dir / ("out.partial-" + std::to_string(pid_max + 1));
  fs::create_directories(stale + "/maps");
  testing::WriteFile(stale + "/detections.csv", "half");
  const auto r = RunCommand(kExe + kCommands[1] + dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(dir / "out/detections.csv"));
}

// `s` as one word for the shell that RunCommand starts.
std::string ShellWord(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

TEST(OutputFolderTest, PlotsAreMadeWhateverCharactersTheFolderNameHas) {
  if (RunCommand("/usr/bin/python3 -c 'import matplotlib'").exit_code != 0) {
    GTEST_SKIP() << "no python3-matplotlib";
  }
  testing::ScratchDir dir("outrule");
  const std::string out = dir / "it's a \"run\"; $HOME `x`";
  const auto r = RunCommand(kExe + " run --quiet --max-frames 3 --out " + ShellWord(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("warning")));
  for (const char* png : {"statistic_vs_range.png", "delta_dsnr_vs_time.png", "image_track.png"}) {
    EXPECT_TRUE(fs::exists(out + "/" + png)) << png << "\n" << r.output;
  }
}

}  // namespace
}  // namespace daasim
