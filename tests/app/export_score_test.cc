// `daasim export` and `daasim score` end to end: the real binary. The exported frames and
// truth must be the very frames and truth `daasim run` works on, and scoring our own
// detector's output with `daasim score` must reproduce `daasim run`'s figures wherever the
// two define the same thing (docs/formats.md, "Agreement with daasim run").

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "test_util.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
using testing::RunCommand;
namespace fs = std::filesystem;

const std::string kExe = DAASIM_EXE;
constexpr int kFrames = 50;

using testing::ReadCsv;
using testing::Row;

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(testing::ReadFile(path));
}

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// The jitter study's large distinct target (jitter_study_low.yaml) on a small sensor with
// the default camera's focal length (fx ≈ 1066 px), so that it renders fast and both
// detectors reach consistent detection within kFrames.
const char* kScenario = R"(name: export_test
description: jitter_study_low on a 320x240 sensor with the default focal length
seed: 7
engagement:
  trajectory: encounter
  encounter:
    encounter_angle_deg: 180
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: 12
    vertical_miss_m: 8
    time_to_cpa_s: 270
    ownship_altitude_m: 450
    ownship_heading_deg: 60
  duration_s: 20
camera:
  width: 320
  height: 240
  fov_h_deg: 17.07
  fov_v_deg: 12.83
jitter:
  level: low
  model: independent
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
)";

// One `daasim run` (with frames and maps) and one `daasim export` of the same scenario and
// seed, shared by the tests below.
class ExportScoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir("export");
    testing::WriteFile(*dir_ / "s.yaml", kScenario);
    const std::string n = " --max-frames " + std::to_string(kFrames);
    auto run = RunCommand(kExe + " run " + *dir_ / "s.yaml" + n +
                          " --quiet --no-plots --frames-png --maps --out " + *dir_ / "run");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    // The same engagement (same truth) with a noisier sensor, every frame declared
    // (thresholds 0) and a tracking radius of 0.7 px, so that tracking, false alarms
    // (estimates off the target) and operational detection depend on each frame.
    testing::WriteFile(*dir_ / "cal.json", R"({"thresholds": {"hmm": 0, "viterbi": 0}})");
    testing::WriteFile(*dir_ / "s_low.yaml", std::string(kScenario) +
                                                 "  sensor:\n    read_noise_dn: 4\n"
                                                 "eval:\n  track_radius_px: 0.7\n");
    auto low = RunCommand(kExe + " run " + *dir_ / "s_low.yaml" + n +
                          " --quiet --no-plots --calibration " + *dir_ / "cal.json" + " --out " +
                          *dir_ / "run_low");
    ASSERT_EQ(low.exit_code, 0) << low.output;
    auto exp =
        RunCommand(kExe + " export " + *dir_ / "s.yaml" + n + " --quiet --out " + *dir_ / "exp");
    ASSERT_EQ(exp.exit_code, 0) << exp.output;
    EXPECT_THAT(exp.output, HasSubstr("daasim export export_test: 50 frames"));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string D(const std::string& p) { return *dir_ / p; }
  static testing::ScratchDir* dir_;
};
testing::ScratchDir* ExportScoreTest::dir_ = nullptr;

constexpr size_t kStageColumns = 9;  // stab_applied ... residual_dy_px

std::string FramePng(int f) {
  char b[40];
  std::snprintf(b, sizeof(b), "frames/frame_%06d.png", f);
  return b;
}

// Export's truth.csv is run's without the stabilisation stage's columns, which run
// appends to every line (export runs no stage).
std::string WithoutStageColumns(const std::string& csv) {
  const size_t cols = std::count(csv.begin(), csv.begin() + csv.find('\n'), ',') + 1;
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    size_t cut = line.size();
    for (size_t i = 0, seen = 0; i < line.size(); ++i) {
      if (line[i] == ',' && ++seen == cols - kStageColumns) {
        cut = i;
        break;
      }
    }
    out += line.substr(0, cut) + "\n";
  }
  return out;
}

TEST_F(ExportScoreTest, FramesAndTruthCsvAreRunsBytes) {
  const std::string run = testing::ReadFile(D("run/truth.csv"));
  ASSERT_NE(run.find(",stab_applied,"), std::string::npos);
  EXPECT_EQ(testing::ReadFile(D("exp/truth.csv")), WithoutStageColumns(run));
  for (int f = 0; f < kFrames; ++f) {
    const std::string png = testing::ReadFile(D("exp/" + FramePng(f)));
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_TRUE(png == testing::ReadFile(D("run/" + FramePng(f)))) << "frame " << f;
  }
  EXPECT_FALSE(fs::exists(D("exp/" + FramePng(kFrames))));
  // --every 3 renders only the frames it keeps; they are still run's frames.
  auto r = RunCommand(kExe + " export " + D("s.yaml") +
                      " --max-frames 20 --every 3 --quiet --out " + D("every"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int n = 0;
  for (const auto& e : fs::directory_iterator(D("every/frames")))
    n += e.path().extension() == ".png";
  EXPECT_EQ(n, 7);  // 0, 3, ..., 18
  EXPECT_TRUE(testing::ReadFile(D("every/" + FramePng(18))) ==
              testing::ReadFile(D("run/" + FramePng(18))));
  const auto rows = ReadCsv(D("every/truth.csv"));
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[6].at("frame"), "18");
  const auto gt = ReadJson(D("every/groundtruth.json"));
  const auto& meta = gt["samples"]["export_test_seed7"]["metadata"];
  EXPECT_EQ(meta["every"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(meta["frame_rate_hz"].get<double>(), 5.0);
}

TEST_F(ExportScoreTest, GroundTruthJsonAgreesWithTruthCsv) {
  const auto gt = ReadJson(D("exp/groundtruth.json"));
  ASSERT_TRUE(gt["samples"].contains("export_test_seed7"));
  const auto& flight = gt["samples"]["export_test_seed7"];
  const auto& meta = flight["metadata"];
  EXPECT_EQ(meta["resolution"]["width"].get<int>(), 320);
  EXPECT_EQ(meta["resolution"]["height"].get<int>(), 240);
  EXPECT_NEAR(meta["camera"]["cx_px"].get<double>(), 159.5, 1e-12);
  EXPECT_NEAR(meta["camera"]["cy_px"].get<double>(), 119.5, 1e-12);
  EXPECT_NEAR(meta["camera"]["fx_px"].get<double>(), 1066, 2);
  EXPECT_EQ(meta["frames"].get<int>(), kFrames);
  const auto truth = ReadCsv(D("exp/truth.csv"));
  const auto& entities = flight["entities"];
  ASSERT_EQ(entities.size(), truth.size());
  int in_view = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    SCOPED_TRACE(i);
    const Row& t = truth[i];
    const auto& e = entities[i];
    EXPECT_EQ(e["blob"]["frame"].get<int>(), std::stoi(t.at("frame")));
    EXPECT_EQ(e["img_name"].get<std::string>(), FramePng(static_cast<int>(i)).substr(7));
    EXPECT_NEAR(e["time"].get<int64_t>() * 1e-9, std::stod(t.at("t_s")), 1e-6);
    EXPECT_EQ(e["flight_id"].get<std::string>(), "export_test_seed7");
    const bool view = t.at("in_view") == "1";
    EXPECT_EQ(e["daasim"]["in_view"].get<bool>(), view);
    ASSERT_EQ(e.contains("bb"), view);
    if (!view) continue;
    ++in_view;
    // bb = [left, top, width, height] of truth.csv's box, same pixel convention; truth.csv
    // has 4 decimals.
    const double u0 = std::stod(t.at("bbox_u_min_px")), v0 = std::stod(t.at("bbox_v_min_px"));
    const double u1 = std::stod(t.at("bbox_u_max_px")), v1 = std::stod(t.at("bbox_v_max_px"));
    const auto& bb = e["bb"];
    EXPECT_NEAR(bb[0].get<double>(), u0, 0.5e-4);
    EXPECT_NEAR(bb[1].get<double>(), v0, 0.5e-4);
    EXPECT_NEAR(bb[2].get<double>(), u1 - u0, 1e-4);
    EXPECT_NEAR(bb[3].get<double>(), v1 - v0, 1e-4);
    EXPECT_GT(bb[2].get<double>(), 3.0);  // the large distinct target
    EXPECT_NEAR(e["blob"]["range_distance_m"].get<double>(), std::stod(t.at("range_m")), 0.5e-4);
    EXPECT_EQ(e["labels"]["is_above_horizon"].get<int>(), t.at("above_horizon") == "1" ? 1 : -1);
    EXPECT_EQ(e["id"].get<std::string>(), "Airplane1");
    EXPECT_NEAR(e["daasim"]["center"][0].get<double>(), std::stod(t.at("img_u_px")), 0.5e-4);
    EXPECT_NEAR(e["daasim"]["center"][1].get<double>(), std::stod(t.at("img_v_px")), 0.5e-4);
    EXPECT_NEAR(e["daasim"]["tti_s"].get<double>(), std::stod(t.at("tti_s")), 0.5e-4);
  }
  EXPECT_EQ(in_view, kFrames);
}

// Consistent detection as daasim run defines it, from the filter maps: per frame, the
// best pixel on the target disc (centre within max(1 px, half-extent) of the truth,
// eval.target_radius_min_px = 1) and the best pixel elsewhere, as two detections. Scored
// with --radius 1 --match extent the disc is the same, so the figures must be equal.
TEST_F(ExportScoreTest, ScoreOfTheFilterMapsReproducesRunsConsistentDetection) {
  const auto summary = ReadJson(D("run/summary.json"));
  const nlohmann::json gt = ReadJson(D("exp/groundtruth.json"));
  const auto& entities = gt["samples"]["export_test_seed7"]["entities"];
  for (const char* algo : {"hmm", "viterbi"}) {
    SCOPED_TRACE(algo);
    const auto& s = summary["algorithms"][algo];
    ASSERT_TRUE(s["consistent_detection"].get<bool>())
        << "the scenario must detect within the frames";
    std::string csv = "frame,x,y,score\n";
    char line[160];
    for (int f = 0; f < kFrames; ++f) {
      char name[64];
      std::snprintf(name, sizeof(name), "run/maps/%s_%06d.tiff", algo, f);
      const cv::Mat m = cv::imread(D(name), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(m.type(), CV_32F) << name;
      const auto& e = entities[f];
      const bool view = e["daasim"]["in_view"].get<bool>();
      double u = 0, v = 0, radius = 0;
      if (view) {
        u = e["daasim"]["center"][0].get<double>();
        v = e["daasim"]["center"][1].get<double>();
        const double w = e["bb"][2].get<double>(), h = e["bb"][3].get<double>();
        radius = std::max(1.0, 0.5 * std::sqrt(w * w + h * h));
      }
      float best[2] = {-1e30f, -1e30f};
      int at[2][2] = {{-1, -1}, {-1, -1}};
      for (int r = 0; r < m.rows; ++r) {
        for (int c = 0; c < m.cols; ++c) {
          const double x = c - u, y = r - v;
          const int k = view && std::sqrt(x * x + y * y) <= radius ? 0 : 1;
          const float val = m.at<float>(r, c);
          if (at[k][0] < 0 || val > best[k]) {
            best[k] = val;
            at[k][0] = c;
            at[k][1] = r;
          }
        }
      }
      for (int k = 0; k < 2; ++k) {
        if (at[k][0] < 0) continue;
        std::snprintf(line, sizeof(line), "%d,%d,%d,%.17g\n", f, at[k][0], at[k][1],
                      static_cast<double>(best[k]));
        csv += line;
      }
    }
    const std::string det = D(std::string("maps_") + algo + ".csv");
    testing::WriteFile(det, csv);
    const std::string json = D(std::string("maps_") + algo + ".json");
    auto r = RunCommand(kExe + " score --truth " + D("exp") + " --detections " + det +
                        " --radius 1 --match extent --window 10 --json " + json);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto j = ReadJson(json);
    ASSERT_TRUE(j["consistent_detection"].get<bool>()) << r.output;
    EXPECT_EQ(j["detection_frame"].get<int>(), s["detection_frame"].get<int>());
    EXPECT_EQ(j["detection_range_m"].get<double>(), s["detection_range_m"].get<double>());
    EXPECT_EQ(j["detection_time_to_impact_s"].get<double>(),
              s["detection_time_to_impact_s"].get<double>());
    EXPECT_EQ(j["detection_time_s"].get<double>(), s["detection_time_s"].get<double>());
    std::printf(
        "[   info   ] %s: run and score: consistent detection at frame %d, range %.2f m, TTI %.2f "
        "s\n",
        algo, j["detection_frame"].get<int>(), j["detection_range_m"].get<double>(),
        j["detection_time_to_impact_s"].get<double>());
  }
}

// Operational detection, false alarms and tracking as daasim run defines them, from its
// own detections.csv: the per-frame estimate (col, row) with its statistic as the one
// detection of each frame, scored at run's threshold. Declarations count as on the
// target within max(2 px, half-extent): --match extent --radius 2; tracking is the
// paper's 2 px rule: --match centre --radius 2.
TEST_F(ExportScoreTest, ScoreOfRunsDetectionsReproducesRunsOperationalFigures) {
  int false_alarms = 0;
  for (const std::string run : {"run", "run_low"}) {
    for (const char* algo : {"hmm", "viterbi"}) {
      SCOPED_TRACE(run + " " + algo);
      const auto summary = ReadJson(D(run + "/summary.json"));
      const auto rows = ReadCsv(D(run + "/detections.csv"));
      const auto& s = summary["algorithms"][algo];
      std::string csv = "frame,x,y,score\n";
      for (const Row& d : rows) {
        if (d.at("algorithm") != algo) continue;
        csv +=
            d.at("frame") + "," + d.at("col") + "," + d.at("row") + "," + d.at("statistic") + "\n";
      }
      const std::string det = D(run + "_" + algo + ".csv");
      testing::WriteFile(det, csv);
      const std::string json = D(run + "_" + algo + ".json");
      char threshold[64];
      std::snprintf(threshold, sizeof(threshold), "%.17g", s["threshold"].get<double>());
      const std::string radius = run == "run" ? "2" : "0.7";
      auto score = [&](const std::string& match, const std::string& out) {
        return RunCommand(kExe + " score --truth " + D("exp") + " --detections " + det +
                          " --match " + match + " --radius " + radius +
                          " --window 10 --threshold " + threshold + " --json " + out);
      };
      auto r = score("extent", json);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const auto j = ReadJson(json);
      const std::string json_centre = D(run + "_" + algo + "_centre.json");
      r = score("centre", json_centre);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const auto jc = ReadJson(json_centre);
      EXPECT_EQ(j["operational_detection_frame"].get<int>(),
                s["operational_detection_frame"].get<int>());
      if (s["operational_detection_frame"].get<int>() >= 0) {
        EXPECT_EQ(j["operational_detection_range_m"].get<double>(),
                  s["operational_detection_range_m"].get<double>());
        EXPECT_EQ(j["operational_time_to_impact_s"].get<double>(),
                  s["operational_time_to_impact_s"].get<double>());
      }
      EXPECT_EQ(j["false_alarms"].get<int>(), s["false_alarms"].get<int>());
      EXPECT_NEAR(j["false_alarms_per_hour"].get<double>(),
                  s["false_alarms_per_hour"].get<double>(),
                  1e-9 * (1 + s["false_alarms_per_hour"].get<double>()));
      EXPECT_NEAR(jc["tracking_fraction"].get<double>(), s["tracking_fraction"].get<double>(),
                  1e-12);
      false_alarms += j["false_alarms"].get<int>();
      std::printf(
          "[   info   ] %s %s at threshold %s: operational frame %d, false alarms %d, "
          "tracking %.3f (run and score)\n",
          run.c_str(), algo, threshold, j["operational_detection_frame"].get<int>(),
          j["false_alarms"].get<int>(), jc["tracking_fraction"].get<double>());
    }
  }
  EXPECT_GT(false_alarms, 0) << "the comparison should include false alarms";
}

TEST_F(ExportScoreTest, CiExitStatusFollowsTheRequirements) {
  // The truth centres themselves: detected from the first window on, no false alarm.
  const nlohmann::json gt = ReadJson(D("exp/groundtruth.json"));
  const auto& entities = gt["samples"]["export_test_seed7"]["entities"];
  std::string csv = "frame,x,y,score\n";
  for (const auto& e : entities) {
    char line[160];
    std::snprintf(line, sizeof(line), "%d,%.6f,%.6f,1\n", e["blob"]["frame"].get<int>(),
                  e["daasim"]["center"][0].get<double>(), e["daasim"]["center"][1].get<double>());
    csv += line;
  }
  csv += "3,10,10,0.5\n";  // one weaker false alarm
  testing::WriteFile(D("ci.csv"), csv);
  const std::string base = kExe + " score --truth " + D("exp") + " --detections " + D("ci.csv");
  auto ok = RunCommand(base + " --json " + D("ci.json"));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const auto j = ReadJson(D("ci.json"));
  EXPECT_EQ(j["detection_frame"].get<int>(), 9);
  EXPECT_EQ(j["threshold"].get<double>(), 0.5);  // the lowest with no false alarm
  EXPECT_EQ(j["false_alarms"].get<int>(), 0);
  EXPECT_EQ(j["encounters"].size(), 1u);
  EXPECT_EQ(j["encounter_detection_rate"].get<double>(), 1.0);
  const double range = j["detection_range_m"].get<double>();
  char flag[96];
  std::snprintf(flag, sizeof(flag), " --min-detection-range %.3f", range - 1);
  auto pass = RunCommand(base + flag + " --min-encounter-detection-rate 1");
  EXPECT_EQ(pass.exit_code, 0) << pass.output;
  EXPECT_THAT(pass.output, HasSubstr("daasim score: PASS (2 requirements met)"));
  std::snprintf(flag, sizeof(flag), " --min-detection-range %.3f", range + 1);
  auto fail = RunCommand("(" + base + flag + " 2>&1 >/dev/null)");  // stderr only
  EXPECT_EQ(fail.exit_code, 1) << fail.output;
  EXPECT_EQ(Lines(fail.output), 1) << fail.output;
  EXPECT_THAT(fail.output, HasSubstr("daasim score: FAIL: detection range at zero false alarms"));
  EXPECT_THAT(fail.output, HasSubstr("(--min-detection-range)"));
  // At a threshold below the false alarm's score: 1 false alarm in 50 frames at 15 Hz.
  auto far =
      RunCommand(base + " --threshold 0.1 --max-false-alarms-per-hour 100 --json " + D("far.json"));
  EXPECT_EQ(far.exit_code, 1) << far.output;
  EXPECT_THAT(far.output,
              HasSubstr("false alarms per hour 1080 > 100 (--max-false-alarms-per-hour)"));
  EXPECT_EQ(ReadJson(D("far.json"))["false_alarms"].get<int>(), 1);
  EXPECT_EQ(RunCommand(base + " --threshold 0.1 --max-false-alarms-per-hour 2000").exit_code, 0);
}

TEST_F(ExportScoreTest, BadInputExitsTwoWithOneLine) {
  using namespace std::string_literals;
  const std::string exp = " --truth " + D("exp");
  struct Case {
    std::string csv, expect;
  };
  const std::vector<Case> cases = {
      {"frame,x,y\n", "bad0.csv:1: header must be frame,x,y,score (got frame,x,y)"},
      {"frame,x,y,score\n0,1,2,3\n1,abc,2,3\n", "bad1.csv:3: x must be a finite number (got abc)"},
      {"frame,x,y,score\n0,1,2,nan\n", "bad2.csv:2: score must be a finite number (got nan)"},
      {"frame,x,y,score\n50,1,2,3\n",
       "bad3.csv:2: frame not in the exported truth (frames 0..49 every 1) (got 50)"},
      {"frame,x,y,score\n1.5,1,2,3\n", "bad4.csv:2: frame must be an integer (got 1.5)"},
      {"frame,x,y,score\n0,1,2\n", "bad5.csv:2: expected 4 columns frame,x,y,score (got 0,1,2)"},
      {"", "bad6.csv: empty file"},
      // strtod stopped at the NUL: the row read as x = 1 and was scored.
      {"frame,x,y,score\n0,1\0junk,2,3\n"s, "bad7.csv:2: NUL byte in the line"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = D("bad" + std::to_string(i) + ".csv");
    testing::WriteFile(path, cases[i].csv);
    auto r = RunCommand(kExe + " score" + exp + " --detections " + path);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(cases[i].expect));
    EXPECT_EQ(Lines(r.output), 1) << r.output;
  }
  auto missing =
      RunCommand(kExe + " score --truth " + D("nowhere") + " --detections " + D("bad1.csv"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("nowhere/groundtruth.json: no such file"));
  EXPECT_EQ(Lines(missing.output), 1) << missing.output;
  auto no_det = RunCommand(kExe + " score" + exp + " --detections " + D("none.csv"));
  EXPECT_EQ(no_det.exit_code, 2);
  EXPECT_THAT(no_det.output, HasSubstr("none.csv: no such file"));
  auto no_flag = RunCommand(kExe + " score" + exp);
  EXPECT_EQ(no_flag.exit_code, 2);
  EXPECT_THAT(no_flag.output, HasSubstr("--detections: is required"));
  fs::create_directories(D("badgt"));
  testing::WriteFile(D("badgt/groundtruth.json"), "{\"samples\": {}}");
  auto bad_gt =
      RunCommand(kExe + " score --truth " + D("badgt") + " --detections " + D("bad1.csv"));
  EXPECT_EQ(bad_gt.exit_code, 2);
  EXPECT_THAT(bad_gt.output, HasSubstr("exactly one flight"));
  auto no_out = RunCommand(kExe + " export " + D("s.yaml") + " --max-frames 2");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_THAT(no_out.output, HasSubstr("--out: is required"));
  // A failing export leaves no output folder and no staging folder behind.
  testing::WriteFile(D("bad.yaml"), "name: x\njitter:\n  levle: low\n");
  auto bad_yaml = RunCommand(kExe + " export " + D("bad.yaml") + " --out " + D("bad_out"));
  EXPECT_EQ(bad_yaml.exit_code, 2);
  EXPECT_THAT(bad_yaml.output, HasSubstr("bad.yaml:3:3: jitter: unknown key"));
  EXPECT_EQ(Lines(bad_yaml.output), 1) << bad_yaml.output;
  for (const auto& e : fs::directory_iterator(dir_->str())) {
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
    EXPECT_NE(e.path().filename().string(), "bad_out");
  }
}

// Ground truth files that crashed daasim score or ended in "internal error" (exit 1).
TEST_F(ExportScoreTest, BadTruthFilesExitTwoWithOneLine) {
  const std::string det = D("truth_centres.csv");
  testing::WriteFile(det, "frame,x,y,score\n0,1,2,3\n");
  auto score = [&](const std::string& dir) {
    return RunCommand(kExe + " score --truth " + D(dir) + " --detections " + det);
  };
  // 150000 levels under metadata: nlohmann parsed them, and copying the metadata
  // (json::value) recursed once per level until the stack overflowed (rc 139, silent).
  fs::create_directories(D("deep"));
  const std::string entity =
      R"({"blob": {"frame": 0}, "daasim": {"t_s": 0, "in_view": true, "center": [1, 2],
          "range_m": 5, "tti_s": 1}})";
  testing::WriteFile(D("deep/groundtruth.json"),
                     R"({"samples": {"f": {"metadata": {"frame_rate_hz": 10, "every": 1, "x": )" +
                         std::string(150000, '[') + std::string(150000, ']') +
                         R"(}, "entities": [)" + entity + "]}}}");
  auto deep = score("deep");
  EXPECT_EQ(deep.exit_code, 2) << deep.output;
  EXPECT_THAT(deep.output, HasSubstr("deep/groundtruth.json: not valid JSON: nested deeper than "
                                     "64 arrays/objects"));
  EXPECT_EQ(Lines(deep.output), 1) << deep.output;
  // groundtruth.json a directory: the read threw std::ios_base::failure.
  fs::create_directories(D("dirgt/groundtruth.json"));
  auto dir = score("dirgt");
  EXPECT_EQ(dir.exit_code, 2) << dir.output;
  EXPECT_THAT(dir.output, HasSubstr("dirgt/groundtruth.json: is a directory, expected a file"));
  EXPECT_EQ(Lines(dir.output), 1) << dir.output;
  // A flight that is not an object: nlohmann's type_error escaped.
  fs::create_directories(D("numgt"));
  testing::WriteFile(D("numgt/groundtruth.json"), R"({"samples": {"f": 5}})");
  auto num = score("numgt");
  EXPECT_EQ(num.exit_code, 2) << num.output;
  EXPECT_THAT(num.output,
              HasSubstr("numgt/groundtruth.json: samples.f: a flight must be an object"));
  EXPECT_EQ(Lines(num.output), 1) << num.output;
  // The detections file a directory.
  auto det_dir = RunCommand(kExe + " score --truth " + D("exp") + " --detections " + D("dirgt"));
  EXPECT_EQ(det_dir.exit_code, 2) << det_dir.output;
  EXPECT_THAT(det_dir.output, HasSubstr("dirgt: is a directory, expected a file"));
}

// The window rule on a hand-made truth: 14 frames in view at ranges 1400, 1300, ... m.
TEST(ScoreRulesTest, HandComputedConsistentDetectionAndEncounters) {
  testing::ScratchDir dir("rules");
  nlohmann::json entities = nlohmann::json::array();
  for (int f = 0; f < 14; ++f) {
    entities.push_back({{"time", f * 100000000LL},
                        {"blob", {{"frame", f}, {"range_distance_m", 1400.0 - 100 * f}}},
                        {"id", "Airplane1"},
                        {"bb", {99.0, 49.0, 2.0, 2.0}},
                        {"img_name", "x.png"},
                        {"daasim",
                         {{"t_s", 0.1 * f},
                          {"in_view", true},
                          {"center", {100.0, 50.0}},
                          {"range_m", 1400.0 - 100 * f},
                          {"tti_s", 14.0 - f}}}});
  }
  const nlohmann::json gt = {
      {"samples",
       {{"f", {{"metadata", {{"frame_rate_hz", 10.0}, {"every", 1}}}, {"entities", entities}}}}}};
  fs::create_directories(dir / "t");
  testing::WriteFile(dir / "t/groundtruth.json", gt.dump());
  // Target found (score 5) in every frame but frame 1; a false alarm of 6 in frame 3,
  // one of 4 in frame 12, and a detection 3 px off the centre in frame 2 (not matched:
  // radius max(2, 1.41 px half-extent of the 2x2 box)), a false alarm of 1. W = 4:
  // windows ending at 3, 4 hold frame 1 (no target), those ending at 5, 6 frame 3's
  // 6 > 5; the first clean window is 4..7 → frame 7 (range 700 m, TTI 7 s), thresholds
  // in [-inf, 5).
  std::string csv = "frame,x,y,score\n";
  for (int f = 0; f < 14; ++f) {
    if (f != 1) csv += std::to_string(f) + ",100.4,50.6,5\n";
  }
  csv += "3,10,10,6\n12,300,10,4\n2,103,50,1\n";
  testing::WriteFile(dir / "d.csv", csv);
  auto r =
      RunCommand(kExe + " score --truth " + dir / "t" + " --detections " + dir / "d.csv" +
                 " --window 4 --encounter-range 1000 --encounter-hits 2 --json " + dir / "o.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = ReadJson(dir / "o.json");
  EXPECT_EQ(j["detection_frame"].get<int>(), 7);
  EXPECT_EQ(j["detection_range_m"].get<double>(), 700.0);
  EXPECT_EQ(j["detection_time_to_impact_s"].get<double>(), 7.0);
  EXPECT_TRUE(j["detection_threshold_low"].is_null());  // -inf: no false alarm in 4..7
  EXPECT_EQ(j["detection_threshold_high"].get<double>(), 5.0);
  // Default threshold: the lowest with no false alarm = 6 > every target score: nothing
  // declared, so no operational detection and the encounter (frames 4..13) is missed.
  EXPECT_EQ(j["threshold"].get<double>(), 6.0);
  EXPECT_EQ(j["operational_detection_frame"].get<int>(), -1);
  ASSERT_EQ(j["encounters"].size(), 1u);
  EXPECT_EQ(j["encounters"][0]["first_frame"].get<int>(), 4);
  EXPECT_EQ(j["encounters"][0]["last_frame"].get<int>(), 13);
  EXPECT_FALSE(j["encounters"][0]["detected"].get<bool>());
  // Tracking: the top detection is the target in every frame but 1 (none) and 3 (the 6).
  EXPECT_NEAR(j["tracking_fraction"].get<double>(), 12.0 / 14.0, 1e-12);
  // At threshold 4.5: false alarms 1 (frame 3's 6; frame 12's 4 is below), operational
  // detection after 4 declared frames: 2, 3, 4, 5 → frame 5; encounter detected at its
  // second declared frame, 5 (range 900 m).
  r = RunCommand(kExe + " score --truth " + dir / "t" + " --detections " + dir / "d.csv" +
                 " --window 4 --encounter-range 1000 --encounter-hits 2 --threshold 4.5 --json " +
                 dir / "p.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto p = ReadJson(dir / "p.json");
  EXPECT_EQ(p["false_alarms"].get<int>(), 1);
  EXPECT_NEAR(p["false_alarms_per_hour"].get<double>(), 1 / (1.4 / 3600), 1e-6);
  EXPECT_EQ(p["operational_detection_frame"].get<int>(), 5);
  EXPECT_TRUE(p["encounters"][0]["detected"].get<bool>());
  EXPECT_EQ(p["encounters"][0]["detection_frame"].get<int>(), 5);
  EXPECT_EQ(p["encounters"][0]["detection_range_m"].get<double>(), 900.0);
  EXPECT_EQ(p["encounter_detection_rate"].get<double>(), 1.0);
}

}  // namespace
}  // namespace daasim
