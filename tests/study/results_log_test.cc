// The one reader of a sweep folder (resume, merge, report) and the append-only log.

#include "daasim/study/results_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "daasim/core/error.h"

namespace daasim::study {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class Folder {
 public:
  Folder()
      : path_(fs::temp_directory_path() / ("daasim-results-" + std::to_string(::getpid()) + "-" +
                                           std::to_string(std::random_device()()))) {
    fs::create_directories(path_);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& f) const { return (path_ / f).string(); }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
std::string Read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const ResultsSchema kSchema({"jitter.level"});

std::string Row(int i, const std::string& status = "ok") {
  ResultRow r;
  r.index = i;
  r.part = "p";
  r.seed = 100 + static_cast<uint64_t>(i);
  r.status = status == "ok" ? CaseStatus::kOk : CaseStatus::kFailed;
  r.values = {"low"};
  r.frames = r.ok() ? 4 : 0;
  if (r.ok()) r.algorithms[0] = AlgorithmFigures{};
  return kSchema.FormatRow(r);
}

// A folder of a 4-case sweep whose results.csv is `results`.
void MakeFolder(const Folder& f, const std::string& results) {
  nlohmann::json m;
  m["name"] = "t";
  m["cases"] = 4;
  m["header"] = kSchema.Header();
  Write(f / "manifest.json", m.dump());
  Write(f / "results.csv", results);
}

std::string ReadError(const std::string& dir) {
  try {
    ReadSweepResults(dir, false);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ResultsLogTest, ReadsTypedRowsAndRepairsATornLastLine) {
  Folder f;
  const std::string whole = kSchema.Header() + "\n" + Row(2) + "\n" + Row(0, "failed") + "\n";
  MakeFolder(f, whole + "3,p,1");
  SweepResults r = ReadSweepResults(f.str(), false);
  EXPECT_EQ(r.rows.size(), 2u);
  EXPECT_TRUE(r.rows.at(2).ok());
  EXPECT_EQ(r.rows.at(0).status, CaseStatus::kFailed);
  EXPECT_EQ(r.torn_bytes, 5u);
  EXPECT_EQ(Read(f / "results.csv").size(), whole.size() + 5) << "no repair asked";
  r = ReadSweepResults(f.str(), true);
  EXPECT_EQ(Read(f / "results.csv"), whole);
}

TEST(ResultsLogTest, RefusesADeletedHeaderGarbageAndNanNamingTheLine) {
  Folder f;
  MakeFolder(f, Row(0) + "\n" + Row(1) + "\n");
  EXPECT_THAT(ReadError(f.str()), HasSubstr("results.csv:1: not a results.csv header"));
  MakeFolder(f, kSchema.Header() + "\n" + Row(0) + "\nnot a row at all\n" + Row(1) + "\n");
  EXPECT_THAT(ReadError(f.str()), HasSubstr("results.csv:3: results row has 1 cells"));
  std::string nan = Row(1);
  nan.replace(nan.find(",0,0,0,0,0") + 2, 2, ",nan");  // hmm_tracking_fraction
  MakeFolder(f, kSchema.Header() + "\n" + Row(0) + "\n" + nan + "\n");
  EXPECT_THAT(ReadError(f.str()), HasSubstr("results.csv:3: results column hmm_tracking_fraction"));
  MakeFolder(f, kSchema.Header() + "\n" + Row(4) + "\n");
  EXPECT_THAT(ReadError(f.str()), HasSubstr("beyond the sweep's 4 cases"));
  MakeFolder(f, ResultsSchema({"other"}).Header() + "\n");
  EXPECT_THAT(ReadError(f.str()), HasSubstr("not the one manifest.json names"));
  MakeFolder(f, kSchema.Header() + "\n" + Row(1) + "\n" + Row(1) + "\n");
  EXPECT_EQ(ReadSweepResults(f.str(), false).duplicates, std::vector<int>{1});
}

TEST(ResultsLogTest, AFullDiskIsAnErrorNamingTheFile) {
  AppendLog log("/dev/full", false);
  try {
    log.Append("a line");
    FAIL() << "a write to /dev/full succeeded";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/full: write failed: No space left on device"));
  }
}

TEST(ResultsLogTest, AppendsWholeLines) {
  Folder f;
  {
    AppendLog log(f / "x.csv", true);
    log.Append("a,b");
    log.Append("c");
  }
  EXPECT_EQ(Read(f / "x.csv"), "a,b\nc\n");
}

TEST(ResultsLogTest, FormatCaseListJoinsRuns) {
  EXPECT_EQ(FormatCaseList({1, 3, 4, 5, 8}), "1, 3-5, 8");
  EXPECT_EQ(FormatCaseList({1, 3, 5}, 2), "1, 3, ...");
}

}  // namespace
}  // namespace daasim::study
