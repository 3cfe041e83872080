#include "daasim/airspace/model.h"

#include <gtest/gtest.h>

#include <string>

#include "daasim/core/error.h"

namespace daasim::airspace {
namespace {

TEST(EncounterModelReader, ShippedCorrelatedModel) {
  const BayesNetModel m = ReadShippedCorrelatedModel();
  ASSERT_EQ(m.initial.size(), 16);
  EXPECT_EQ(m.initial.labels[0], "A");
  EXPECT_EQ(m.initial.labels[2], "\\chi");
  EXPECT_EQ(m.initial.labels[15], "vmd");
  EXPECT_EQ(m.initial.sizes, (std::vector<int>{4, 5, 2, 12, 2, 2, 6, 6, 5, 5, 9, 9, 9, 9, 4, 10}));
  ASSERT_EQ(m.transition.size(), 20);
  EXPECT_EQ(m.transition.labels[16], "\\dot h_1(t+1)");
  ASSERT_EQ(m.temporal_map.size(), 4u);
  EXPECT_EQ(m.temporal_map[0], (std::pair<int, int>{10, 16}));
  // A's parent is L; hmd's are L, v_1, v_2, vmd; chi's are beta and hmd.
  EXPECT_EQ(m.initial.parents[0], (std::vector<int>{1}));
  EXPECT_EQ(m.initial.parents[14], (std::vector<int>{1, 6, 7, 15}));
  EXPECT_EQ(m.initial.parents[2], (std::vector<int>{3, 14}));
  EXPECT_EQ(m.initial.counts[1], (std::vector<double>{194779, 164300, 27406, 2608, 3984}));
  EXPECT_TRUE(m.boundaries[0].empty());
  EXPECT_EQ(m.boundaries[14], (std::vector<double>{0, 0.0822896, 0.5, 1, 3}));
  EXPECT_EQ(m.zero_bins[10], 4);  // [-400, 400) ft/min
  EXPECT_EQ(m.zero_bins[14], -1);
  EXPECT_DOUBLE_EQ(m.resample_rates[12], 0.0794427);
  // The counts are one data set: C_1's columns (parents A, L; A fastest) sum to the
  // joint counts of (A, L), which are A's table.
  for (int j = 0; j < 20; ++j) {
    EXPECT_EQ(m.initial.counts[4][2 * j] + m.initial.counts[4][2 * j + 1], m.initial.counts[0][j]);
  }
}

const char* kSmall =
    "# labels_initial\n\"a\", \"b\"\n# G_initial\n0 1\n0 0\n# r_initial\n2 3\n"
    "# N_initial\n1 3 1 1 1 2 2 2\n# boundaries\n*\n0 1 2 5\n# resample_rates\n0 0\n";

TEST(EncounterModelReader, SmallModel) {
  const BayesNetModel m = ReadEncounterModel(kSmall, "small.txt");
  EXPECT_FALSE(m.has_transition());
  EXPECT_EQ(m.initial.parents[1], (std::vector<int>{0}));
  EXPECT_EQ(m.initial.order, (std::vector<int>{0, 1}));
  std::vector<double> p;
  m.initial.Probabilities(1, 1, 0, &p);
  EXPECT_DOUBLE_EQ(p[0], 2.0 / 6);
}

void ExpectError(const std::string& text, const std::string& where_line) {
  try {
    ReadEncounterModel(text, "m.txt");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), where_line) << e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos);
  return s.replace(at, from.size(), to);
}

TEST(EncounterModelReader, MalformedInputsNameFileAndLine) {
  const std::string ok = kSmall;
  ExpectError(Replace(ok, "1 3 1 1 1 2 2 2", "1 3 1 x 1 2 2 2"), "m.txt:9");    // number
  ExpectError(Replace(ok, "1 3 1 1 1 2 2 2", "1 3 1 1 1 2 2"), "m.txt:9");      // too few
  ExpectError(Replace(ok, "1 3 1 1 1 2 2 2", "1 3 1 1 1 2 2 2 9"), "m.txt:9");  // too many
  ExpectError(Replace(ok, "1 3 1 1 1 2 2 2", "1 3 1 1 1 2 2 -2"), "m.txt:9");   // negative
  ExpectError(Replace(ok, "1 3 1 1 1 2 2 2", "1 3 1 1 1 2 2 nan"), "m.txt:9");  // non-finite
  ExpectError(Replace(ok, "0 0\n# r_", "1 0\n# r_"), "m.txt:3");                // cycle a <-> b
  ExpectError(Replace(ok, "0 1\n0 0", "0 2\n0 0"), "m.txt:4");                  // not 0/1
  ExpectError(Replace(ok, "2 3\n", "2 0\n"), "m.txt:7");                        // size 0
  ExpectError(Replace(ok, "0 1 2 5", "0 1 5"), "m.txt:12");                     // edges vs size
  ExpectError(Replace(ok, "0 1 2 5", "0 2 1 5"), "m.txt:12");                   // not increasing
  ExpectError(Replace(ok, "# resample_rates\n0 0\n", ""), "m.txt:13");          // missing section
  ExpectError(Replace(ok, "# boundaries", "# bounds"), "m.txt:10");             // unknown section
  ExpectError("x\n" + ok, "m.txt:1");                                           // text before
  ExpectError(ok + "# r_initial\n2 3\n", "m.txt:15");                           // repeated
  ExpectError(Replace(ok, "rates\n0 0", "rates\n0 1.5"), "m.txt:14");           // rate > 1
}

TEST(EncounterModelReader, ArbitraryTextIsSafe) {
  // Truncations and byte flips of a real file: every one parses or throws daasim::Error.
  const std::string text = kSmall;
  for (size_t cut = 0; cut <= text.size(); ++cut) {
    try {
      ReadEncounterModel(text.substr(0, cut), "cut");
    } catch (const Error&) {
    }
    std::string flipped = text;
    if (cut < text.size()) flipped[cut] = static_cast<char>(flipped[cut] ^ 0x5a);
    try {
      ReadEncounterModel(flipped, "flip");
    } catch (const Error&) {
    }
  }
}

}  // namespace
}  // namespace daasim::airspace
