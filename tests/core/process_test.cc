#include "daasim/core/process.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <fstream>

#include "daasim/core/error.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;

TEST(RunProcessTest, ReturnsTheExitStatus) {
  EXPECT_EQ(RunProcess({"sh", "-c", "exit 0"}).exit_code, 0);
  EXPECT_TRUE(RunProcess({"true"}).ok());
  const ProcessResult r = RunProcess({"sh", "-c", "exit 3"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.signal, 0);
  EXPECT_FALSE(r.ok());
}

TEST(RunProcessTest, ArgumentsArriveVerbatimWithoutAShell) {
  const ProcessResult r =
      RunProcess({"printf", "%s|", "a b", "'q'", "$HOME", "x; touch /nonexistent", "*"}, true);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output, "a b|'q'|$HOME|x; touch /nonexistent|*|");
}

TEST(RunProcessTest, CapturesStdoutAndStderrAndStdinIsEmpty) {
  const ProcessResult r = RunProcess({"sh", "-c", "echo out; echo err >&2; cat; echo end"}, true);
  EXPECT_EQ(r.output, "out\nerr\nend\n");
}

TEST(RunProcessTest, ReportsASignal) {
  const ProcessResult r = RunProcess({"sh", "-c", "kill -TERM $$"});
  EXPECT_EQ(r.exit_code, -1);
  EXPECT_EQ(r.signal, SIGTERM);
}

TEST(RunProcessTest, SpawnFailureThrowsNamingTheProgram) {
  try {
    RunProcess({"daasim-no-such-program-xyz", "arg"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("daasim-no-such-program-xyz: cannot start program"));
  }
  EXPECT_THROW(RunProcess({"/dev/null"}), Error);  // exists, not executable
}

TEST(ProcessExistsTest, LiveAndImpossiblePids) {
  long long pid_max = 4194304;
  std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
  EXPECT_TRUE(ProcessExists(::getpid()));
  EXPECT_TRUE(ProcessExists(1));
  EXPECT_FALSE(ProcessExists(pid_max + 1));
  EXPECT_FALSE(ProcessExists(0));
  EXPECT_FALSE(ProcessExists(-1));
  EXPECT_FALSE(ProcessExists(1LL << 40));
}

}  // namespace
}  // namespace daasim
