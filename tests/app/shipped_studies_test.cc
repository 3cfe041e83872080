// The shipped studies' results.csv, pinned: the jitter study whole and the geometry
// study's first shard, run by today's binary, against the rows committed in
// tests/data/studies/ (first made by the binary before the pipeline/study split of 0.2.0;
// tests/data/studies/*_results.csv hold the whole studies: `daasim sweep
// scenarios/studies/<study>.yaml --workers 2`). A refactor that is meant to change nothing
// must pass this unchanged.
// Changed on purpose by issue 13 (both files regenerated): the eight stab_ columns at the
// end of every row (the stabilisation stage's figures); the jitter study's new part
// "stabilization" (cases 30-59, and its varied key stabilization.method); and the HMM's
// TDSNR/FDSNR/ΔDSNR columns (hmm_mean_tdsnr_db, hmm_mean_fdsnr_db, hmm_mean_delta_dsnr_db,
// hmm_detection_delta_dsnr_db), whose P values now floor at the uniform prior
// (eval.hmm_min_value uniform, docs/metrics.md). Compared cell by cell, no other cell of
// the earlier cases changed. Then regenerated once more for the likelihood table
// retrained on scenes no reported comparison uses (docs/validation.md): only hmm_*
// columns moved (ranges, tracking, false alarms, ΔDSNR), no viterbi_* or stab_* cell.
// Then the jitter study's 12 gyro/hybrid rows (cases 36-39, 46-49, 56-59) for the 16-bit
// fixed-point homography warp (docs/stabilize.md): only the hmm_/viterbi_ TDSNR, FDSNR
// and ΔDSNR columns moved (by < 2 dB, most by < 0.1); no range, tracking, false-alarm or
// stab_ cell, and no row of another method. Then those 12 rows again for the two-pass
// homography warp (warp.h): only hmm_/viterbi_ TDSNR, FDSNR and ΔDSNR cells (by < 1.7 dB,
// most by < 0.1) and two tracking fractions by one frame of 150 (case 49 HMM, case 59
// Viterbi; both hybrid); no range, false-alarm or stab_ cell, no row of another method.
// Then the six phase rows (cases 34, 35, 44, 45, 54, 55) for PhaseMotion's one-pass
// whitening and smaller LK region: stab_ error/residual cells by < 1.1e-4 px, hmm_/viterbi_
// TDSNR, FDSNR and ΔDSNR cells by < 0.003 dB; no range, tracking, false-alarm or
// no-estimate cell, no row of another method.
// Text and integer
// cells must match exactly; other numbers to 1e-9 relative, so that a host whose
// vector width differs from the one the rows came from (the HMM promises agreement to
// a float tolerance, not bits) does not fail on the last digits of a ΔDSNR. On the host
// the rows were made on, the files were also compared byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "test_util.h"

namespace daasim {
namespace {

const std::string kExe = DAASIM_EXE;
const std::string kSource = DAASIM_SOURCE_DIR;

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell.push_back(c);
    }
  }
  cells.push_back(cell);
  return cells;
}

struct Results {
  std::string header;
  std::map<int, std::string> rows;  // case index -> line
};

Results Read(const std::string& path) {
  std::istringstream in(testing::ReadFile(path));
  Results r;
  std::getline(in, r.header);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) r.rows[std::stoi(line)] = line;
  }
  return r;
}

bool SameCell(const std::string& a, const std::string& b) {
  if (a == b) return true;
  char* ea = nullptr;
  char* eb = nullptr;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  if (a.empty() || b.empty() || *ea != '\0' || *eb != '\0') return false;
  const bool integer =
      a.find_first_of(".eE") == std::string::npos && b.find_first_of(".eE") == std::string::npos;
  if (integer) return false;
  return std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y));
}

// Every pinned row whose case the run made (all, or one shard's) must match.
void ExpectPinned(const std::string& study, const std::string& flags, int shard_of) {
#if defined(__SANITIZE_ADDRESS__)
  // The pin is the release build's: the sanitizer build runs at -O1 (other float
  // contraction and vectorisation, so other last bits in the HMM's sums) and needs more
  // than ctest's 10 minutes for these 7000 frames.
  GTEST_SKIP() << "pinned results are checked in the release build";
#endif
  testing::ScratchDir dir("pinned-" + study);
  const std::string out = dir / study;
  const auto r = testing::RunCommand(kExe + " sweep " + kSource + "/scenarios/studies/" + study +
                                     ".yaml --out " + out + " --workers 2 --quiet " + flags);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Results got = Read(out + "/results.csv");
  const Results want = Read(kSource + "/tests/data/studies/" + study + "_results.csv");
  ASSERT_EQ(got.header, want.header);
  const std::vector<std::string> columns = Split(want.header);
  int compared = 0;
  for (const auto& [index, line] : want.rows) {
    if (index % shard_of != 0) continue;
    ASSERT_TRUE(got.rows.count(index)) << study << " case " << index << " missing";
    const std::vector<std::string> a = Split(got.rows.at(index)), b = Split(line);
    ASSERT_EQ(a.size(), b.size()) << study << " case " << index;
    for (size_t c = 0; c < a.size(); ++c) {
      EXPECT_TRUE(SameCell(a[c], b[c])) << study << " case " << index << " column " << columns[c]
                                        << ": got " << a[c] << ", pinned " << b[c];
    }
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(got.rows.size())) << "the run made rows nobody pinned";
  EXPECT_GT(compared, 3);
}

TEST(ShippedStudiesTest, JitterStudyResultsAreThePinnedOnes) { ExpectPinned("jitter", "", 1); }

TEST(ShippedStudiesTest, GeometryStudyFirstShardResultsAreThePinnedOnes) {
  ExpectPinned("geometry", "--shard 1/4", 4);
}

}  // namespace
}  // namespace daasim
