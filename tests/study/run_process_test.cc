#include "daasim/study/run_process.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace daasim::study {
namespace {

std::string Read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const std::string kLog =
    (std::filesystem::temp_directory_path() / ("daasim-run-process-" + std::to_string(::getpid())))
        .string();

TEST(RunProcessTest, ReturnsTheExitStatusAndCapturesBothStreams) {
  EXPECT_EQ(RunProcess({"sh", "-c", "echo out; echo err >&2; exit 3"}, kLog), 3);
  EXPECT_EQ(Read(kLog), "out\nerr\n");
  EXPECT_EQ(RunProcess({"sh", "-c", "kill -9 $$"}, kLog), 128 + 9);
  std::remove(kLog.c_str());
}

TEST(RunProcessTest, ArgumentsAreNotShellSyntax) {
  const std::string arg = "it's \"$HOME\"; `false` | x";
  EXPECT_EQ(RunProcess({"printf", "%s", arg}, kLog), 0);
  EXPECT_EQ(Read(kLog), arg);
  std::remove(kLog.c_str());
}

TEST(RunProcessTest, AProgramThatIsNotThereCannotStart) {
  EXPECT_EQ(RunProcess({"/nonexistent/daasim-no-such-program"}, kLog), -1);
  std::remove(kLog.c_str());
}

}  // namespace
}  // namespace daasim::study
