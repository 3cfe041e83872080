#include "daasim/core/files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../app/test_util.h"
#include "daasim/core/error.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

// A pid no process can have: above the kernel's largest.
long long ImpossiblePid() {
  long long pid_max = 4194304;
  std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
  return pid_max + 1;
}

TEST(ReadFileTest, ReturnsEveryByte) {
  testing::ScratchDir dir("files");
  const std::string bytes("a\0b\xff\n", 5);
  testing::WriteFile(dir / "f", bytes);
  EXPECT_EQ(ReadFile(dir / "f"), bytes);
  testing::WriteFile(dir / "empty", "");
  EXPECT_EQ(ReadFile(dir / "empty"), "");
}

TEST(ReadFileTest, ErrorsNameThePath) {
  testing::ScratchDir dir("files");
  EXPECT_EQ(ErrorOf([&] { ReadFile(dir / "missing"); }), dir / "missing" + ": no such file");
  const std::string folder = ErrorOf([&] { ReadFile(dir.str()); });
  EXPECT_EQ(folder, dir.str() + ": is a directory, expected a file");
  EXPECT_THAT(folder, Not(HasSubstr("empty")));
  testing::WriteFile(dir / "file", "x");
  EXPECT_THAT(ErrorOf([&] { ReadFile(dir / "file/below"); }),
              HasSubstr(dir / "file/below" + ": cannot open file: Not a directory"));
}

TEST(WriteFileAtomicallyTest, WritesAndReplacesLeavingNoTemporary) {
  testing::ScratchDir dir("files");
  WriteFileAtomically(dir / "out.txt", "one");
  WriteFileAtomically(dir / "out.txt", std::string("two\0", 4));
  EXPECT_EQ(ReadFile(dir / "out.txt"), std::string("two\0", 4));
  EXPECT_EQ(Names(dir.str()), std::vector<std::string>{"out.txt"});
}

TEST(WriteFileAtomicallyTest, OpenFailureNamesPathAndLeavesNothing) {
  testing::ScratchDir dir("files");
  testing::WriteFile(dir / "plain", "x");  // a file where a folder should be: fails as root too
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(dir / "plain/out.txt", "data"); }),
              HasSubstr(dir / "plain/out.txt" + ": cannot write file"));
  EXPECT_EQ(Names(dir.str()), std::vector<std::string>{"plain"});
}

TEST(WriteFileAtomicallyTest, RenameFailureRemovesTheTemporary) {
  testing::ScratchDir dir("files");
  fs::create_directories(dir / "target/inside");  // rename(file, non-empty folder) fails
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(dir / "target", "data"); }),
              HasSubstr(dir / "target" + ": cannot move file into place"));
  EXPECT_EQ(Names(dir.str()), std::vector<std::string>{"target"});
  EXPECT_EQ(Names(dir / "target"), std::vector<std::string>{"inside"});
}

TEST(WriteFileAtomicallyTest, WriteFailureRemovesTheTemporary) {
  testing::ScratchDir dir("files");
  // A file-size limit fails write() for root as well (EFBIG), like a full disk.
  rlimit old;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string e =
      ErrorOf([&] { WriteFileAtomically(dir / "big", std::string(100000, 'x')); });
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_THAT(e, HasSubstr(dir / "big" + ": write failed: File too large"));
  EXPECT_TRUE(Names(dir.str()).empty());
}

TEST(WriteFileAtomicallyTest, RemovesStaleTemporariesOfDeadProcessesOnly) {
  testing::ScratchDir dir("files");
  const std::string stale = dir / ("out.txt.tmp-" + std::to_string(ImpossiblePid()));
  const std::string huge = dir / "out.txt.tmp-99999999999999999999999";
  const std::string live = dir / ("out.txt.tmp-" + std::to_string(::getppid()));
  const std::string other = dir / ("other.txt.tmp-" + std::to_string(ImpossiblePid()));
  const std::string not_pid = dir / "out.txt.tmp-12ab";
  for (const auto& f : {stale, huge, live, other, not_pid}) testing::WriteFile(f, "x");
  WriteFileAtomically(dir / "out.txt", "data");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(huge));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(not_pid));
}

}  // namespace
}  // namespace daasim
