// `daasim run` end to end: the real binary on shipped scenarios, checked on metrics and on
// the agreement between its outputs — not on pixels.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
using testing::RunCommand;
namespace fs = std::filesystem;

const std::string kExe = DAASIM_EXE;
const std::string kLibrary = std::string(DAASIM_SOURCE_DIR) + "/scenarios/library/";

using testing::ReadCsv;
using testing::Row;

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(testing::ReadFile(path));
}

struct RunOutput {
  nlohmann::json summary;
  std::vector<Row> truth, detections;
};

RunOutput RunScenarioFile(const std::string& scenario, const std::string& out,
                          const std::string& extra = "") {
  auto r = RunCommand(kExe + " run " + scenario + " --quiet --no-plots --out " + out + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  RunOutput o;
  o.summary = ReadJson(out + "/summary.json");
  o.truth = ReadCsv(out + "/truth.csv");
  o.detections = ReadCsv(out + "/detections.csv");
  return o;
}

// The paper's head-on geometry with low jitter. The detection-range band comes from a
// radiometric estimate, not from the run (docs/validation.md): the Boomerang's head-on
// cross-section 0.1 m² at range R covers A = 0.1·fx·fy/R² px² (0.46 px² at 500 m); with
// the default scene its contrast against the sky is ≈ 15–25 DN at the blurred peak
// (σ_PSF 0.7 px) at 470 m and the noise σ ≈ 3 DN, so the peak SNR is ≈ 5–8 at 470 m and
// scales as 1/R². Consistent detection needs SNR ≳ 3 for ten frames in a row
// (R ≲ 470·√(8/3) ≈ 770 m) and cannot fail above SNR ≈ 20 (R ≈ 230 m) unless the
// detector is broken. Band: 230–900 m, with the paper's 412 m and 425 m inside it.
TEST(RunCommandTest, HeadOnLowJitterDetectsInTheDerivedBandAndOutputsAgree) {
  testing::ScratchDir dir("run");
  const RunOutput o = RunScenarioFile(kLibrary + "head_on_low_jitter.yaml", dir / "out");
  const auto& algos = o.summary["algorithms"];
  for (const char* a : {"hmm", "viterbi"}) {
    SCOPED_TRACE(a);
    const auto& s = algos[a];
    ASSERT_TRUE(s["consistent_detection"].get<bool>());
    const double range = s["detection_range_m"].get<double>();
    EXPECT_GE(range, 230.0);
    EXPECT_LE(range, 900.0);
    // summary.json agrees with the CSVs it summarises.
    int rows = 0, false_alarms = 0, tracked = 0, in_view = 0;
    std::map<int, const Row*> truth_by_frame;
    for (const Row& t : o.truth) truth_by_frame[std::stoi(t.at("frame"))] = &t;
    for (const Row& d : o.detections) {
      if (d.at("algorithm") != a) continue;
      ++rows;
      false_alarms += d.at("false_alarm") == "1";
      tracked += d.at("tracked") == "1";
      in_view += truth_by_frame.at(std::stoi(d.at("frame")))->at("in_view") == "1";
    }
    EXPECT_EQ(rows, o.summary["frames"].get<int>());
    EXPECT_EQ(false_alarms, s["false_alarms"].get<int>());
    EXPECT_EQ(in_view, s["frames_in_view"].get<int>());
    EXPECT_NEAR(static_cast<double>(tracked) / in_view, s["tracking_fraction"].get<double>(),
                1e-12);
    const Row& at_detection = *truth_by_frame.at(s["detection_frame"].get<int>());
    EXPECT_NEAR(std::stod(at_detection.at("range_m")), range, 1e-3);
    EXPECT_NEAR(std::stod(at_detection.at("tti_s")), s["detection_time_to_impact_s"].get<double>(),
                1e-3);
  }
  // Table I/II of the paper: the HMM's ΔDSNR is far above the Viterbi filter's.
  EXPECT_GT(algos["hmm"]["detection_delta_dsnr_db"].get<double>(),
            algos["viterbi"]["detection_delta_dsnr_db"].get<double>());
  EXPECT_EQ(o.truth.size(), static_cast<size_t>(o.summary["frames"].get<int>()));
}

// The paper's jitter study (Tables I-II): both algorithms track at low jitter and both
// lose the target at extreme jitter (4-8 px/frame jumps: outside the HMM's 5x5 patch and
// the Viterbi filter's 1 px/frame cells). The scenario's sensor noise (3.5 DN) was chosen
// so that this happens (docs/validation.md); the bands hold the paper's outcome: success
// (> 90 %) at low jitter, and at extreme jitter less than half the low-jitter fraction
// for each algorithm (measured: HMM ~8 %, Viterbi ~26 %).
TEST(RunCommandTest, ExtremeJitterCollapsesBothAlgorithmsTracking) {
  testing::ScratchDir dir("jitter");
  const RunOutput low = RunScenarioFile(kLibrary + "jitter_study_low.yaml", dir / "low");
  const RunOutput extreme =
      RunScenarioFile(kLibrary + "jitter_study_extreme.yaml", dir / "extreme");
  auto fraction = [](const RunOutput& o, const char* a) {
    return o.summary["algorithms"][a]["tracking_fraction"].get<double>();
  };
  EXPECT_GT(fraction(low, "hmm"), 0.9);
  EXPECT_GT(fraction(low, "viterbi"), 0.9);
  EXPECT_LT(fraction(extreme, "hmm"), 0.5 * fraction(low, "hmm"));
  EXPECT_LT(fraction(extreme, "viterbi"), 0.5 * fraction(low, "viterbi"));

  // --baseline: the rule of thumb against the low-jitter run's ΔDSNR.
  const std::string baseline = dir / "low/summary.json";
  const RunOutput checked = RunScenarioFile(kLibrary + "jitter_study_extreme.yaml", dir / "checked",
                                            "--max-frames 40 --baseline " + baseline);
  for (const char* a : {"hmm", "viterbi"}) {
    SCOPED_TRACE(a);
    const auto& s = checked.summary["algorithms"][a];
    const double d0 = low.summary["algorithms"][a]["mean_delta_dsnr_db"].get<double>();
    ASSERT_TRUE(s.contains("rule_of_thumb")) << s.dump(2);
    EXPECT_EQ(s["rule_of_thumb"]["baseline_delta_dsnr_db"].get<double>(), d0);
    EXPECT_EQ(s["rule_of_thumb"]["predicts_success"].get<bool>(),
              s["mean_delta_dsnr_db"].get<double>() > 0.5 * d0);
  }
  // A baseline whose ΔDSNR took P_T another way is refused, not compared.
  nlohmann::json other = low.summary;
  other["eval"]["target_value"] = "mean";
  testing::WriteFile(dir / "mean_baseline.json", other.dump());
  const auto refused = RunCommand(kExe + " run " + kLibrary + "jitter_study_extreme.yaml" +
                                  " --quiet --no-plots --out " + (dir / "refused") +
                                  " --baseline " + (dir / "mean_baseline.json"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.output, HasSubstr("eval.target_value"));
  EXPECT_FALSE(fs::exists(dir / "refused/summary.json"));
}

// The paper's flight-test input: raw extreme jitter (band-limited, > 4 px/frame on most
// frames). The image method's estimates must land near the true background motion (the
// terrain's parallax at these ranges is ≲ 0.3 px/frame, docs/stabilize.md) and take the
// motion the detectors see well below the raw motion; the CSV carries the same figures.
TEST(RunCommandTest, ImageStabilizationTakesOutMostOfTheRawExtremeJitter) {
  testing::ScratchDir dir("stab");
  const RunOutput o =
      RunScenarioFile(kLibrary + "engagement1_flight.yaml", dir / "out", "--max-frames 90");
  const auto& st = o.summary["stabilization"];
  ASSERT_EQ(st["method"], "image") << st.dump(2);
  EXPECT_EQ(st["frames"].get<int>(), 89);
  EXPECT_GT(st["raw_motion_px"]["p95"].get<double>(), 4.0);
  EXPECT_LT(st["no_estimate_fraction"].get<double>(), 0.1);
  EXPECT_LT(st["estimate_error_px"]["rms"].get<double>(), 0.5);
  EXPECT_LT(st["residual_motion_px"]["rms"].get<double>(),
            0.5 * st["raw_motion_px"]["rms"].get<double>());
  int with_estimate = 0;
  double sum2 = 0;
  for (const Row& t : o.truth) {
    if (t.at("stab_valid") != "1" || t.at("motion_valid") != "1") continue;
    ++with_estimate;
    const double ex = std::stod(t.at("stab_dx_px")) - std::stod(t.at("motion_dx_px"));
    const double ey = std::stod(t.at("stab_dy_px")) - std::stod(t.at("motion_dy_px"));
    EXPECT_NEAR(ex, std::stod(t.at("stab_error_dx_px")), 2e-5);
    sum2 += ex * ex + ey * ey;
  }
  EXPECT_EQ(with_estimate, st["estimate_error_px"]["frames"].get<int>());
  EXPECT_NEAR(std::sqrt(sum2 / with_estimate), st["estimate_error_px"]["rms"].get<double>(), 1e-3);
  // Estimates stay in the rendered frame's pixels.
  for (const Row& d : o.detections) {
    const int row = std::stoi(d.at("row")), col = std::stoi(d.at("col"));
    EXPECT_TRUE(row >= -64 && row < 768 + 64 && col >= -64 && col < 1024 + 64) << row << "," << col;
  }
}

TEST(RunCommandTest, SameSeedSameBytesDifferentSeedDifferentTruth) {
  testing::ScratchDir dir("seed");
  const std::string scenario = kLibrary + "engagement1_head_on.yaml";
  RunScenarioFile(scenario, dir / "a", "--max-frames 30");
  RunScenarioFile(scenario, dir / "b", "--max-frames 30");
  RunScenarioFile(scenario, dir / "c", "--max-frames 30 --seed 2");
  for (const char* f : {"/truth.csv", "/detections.csv"}) {
    EXPECT_EQ(testing::ReadFile(dir / "a" + f), testing::ReadFile(dir / "b" + f)) << f;
    EXPECT_NE(testing::ReadFile(dir / "a" + f), testing::ReadFile(dir / "c" + f)) << f;
  }
}

TEST(RunCommandTest, PlotsAndVideoAreWritten) {
  testing::ScratchDir dir("plots");
  auto r = RunCommand(kExe + " run --quiet --max-frames 20 --video --out " + dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("daasim run default: 20 frames"));
  for (const char* f :
       {"statistic_vs_range.png", "delta_dsnr_vs_time.png", "image_track.png", "video.mp4"}) {
    EXPECT_GT(fs::file_size(dir / ("out/" + std::string(f))), 1000u) << f;
  }
}

TEST(RunCommandTest, BadScenarioExitsTwoWithOneLineAndNoOutput) {
  testing::ScratchDir dir("bad");
  testing::WriteFile(dir / "bad.yaml", "name: x\njitter:\n  levle: low\n");
  auto r = RunCommand(kExe + " run " + dir / "bad.yaml" + " --quiet --out " + dir / "out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("bad.yaml:3:3: jitter: unknown key (did you mean 'level'?)"));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  r = RunCommand(kExe + " run " + dir / "missing.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("missing.yaml: no such file"));
}

// libOSMesa is opened when the first frame is rendered (render/src/gl_api.h): a library
// that cannot be opened, or that lacks the GL entry points, is one line naming it and
// DAASIM_OSMESA_LIBRARY, exit 2, and no output.
TEST(RunCommandTest, AnUnloadableOsMesaIsOneLineAndExitTwo) {
  testing::ScratchDir dir("noosmesa");
  const std::string cases[][2] = {{dir / "absent.so", "cannot open shared object file"},
                                  {"libz.so.1", "it lacks OSMesaCreateContextAttribs and"}};
  for (int i = 0; i < 2; ++i) {
    const std::string &library = cases[i][0], &why = cases[i][1];
    const std::string out = dir / ("out" + std::to_string(i));
    auto r = RunCommand("DAASIM_OSMESA_LIBRARY=" + library + " " + kExe +
                        " run --quiet --no-plots --max-frames 5 --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr(library + ": cannot load OSMesa for rendering"));
    EXPECT_THAT(r.output, HasSubstr("DAASIM_OSMESA_LIBRARY"));
    EXPECT_THAT(r.output, HasSubstr(why));
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(RunCommandTest, SchemaPrintsAFileThatRunsTheDefault) {
  testing::ScratchDir dir("schema");
  auto r = RunCommand(kExe + " schema > " + dir / "default.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto a = RunCommand(kExe + " run " + dir / "default.yaml" +
                      " --quiet --no-plots --max-frames 5 --out " + dir / "a");
  auto b = RunCommand(kExe + " run --quiet --no-plots --max-frames 5 --out " + dir / "b");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(testing::ReadFile(dir / "a/detections.csv"),
            testing::ReadFile(dir / "b/detections.csv"));
}

TEST(CalibrateTrainTest, WriteTheirFiles) {
  testing::ScratchDir dir("cal");
  auto c = RunCommand(kExe +
                      " calibrate --quiet --max-frames 60 --settle 20 --far-per-frame 0.05 --out " +
                      dir / "cal.json");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto j = ReadJson(dir / "cal.json");
  EXPECT_EQ(j["target_free_frames"].get<int>(), 40);
  EXPECT_TRUE(j["rate_resolved"].get<bool>());
  auto run = RunCommand(kExe + " run --quiet --no-plots --max-frames 5 --calibration " +
                        dir / "cal.json" + " --out " + dir / "run");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_DOUBLE_EQ(
      ReadJson(dir / "run/summary.json")["algorithms"]["hmm"]["threshold"].get<double>(),
      j["thresholds"]["hmm"].get<double>());
  auto t = RunCommand(kExe + " train --quiet --max-frames 10 --out " + dir / "table.csv");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_THAT(testing::ReadFile(dir / "table.csv"), HasSubstr("cmo_value,ratio\n0,"));
}

// Calibrating on a set: every scenario × seed runs, and the threshold is taken over the pooled
// frames, so it equals what each run alone measured where the rate allows no exceedance.
TEST(CalibrateTrainTest, PoolsScenariosAndSeeds) {
  testing::ScratchDir dir("calpool");
  const std::string common = " calibrate --quiet --max-frames 40 --settle 10 --far-per-frame 1e-6";
  const std::string defaults = dir / "default.yaml";
  ASSERT_EQ(RunCommand(kExe + " run --print-defaults > " + defaults).exit_code, 0);
  std::vector<nlohmann::json> alone;
  for (const char* seed : {"5", "6"}) {
    auto c =
        RunCommand(kExe + common + " --seeds " + seed + " --out " + dir / "s" + seed + ".json");
    ASSERT_EQ(c.exit_code, 0) << c.output;
    alone.push_back(ReadJson(dir / "s" + seed + ".json"));
  }
  // The seed reaches the scene and the noise: the two runs see different clutter.
  EXPECT_NE(alone[0]["max_statistic"]["viterbi"], alone[1]["max_statistic"]["viterbi"]);
  auto c = RunCommand(kExe + common + " " + defaults + " --seeds 5-6 --out " + dir / "p.json");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("60 target-free frames from 2 runs"));
  const auto pooled = ReadJson(dir / "p.json");
  EXPECT_EQ(pooled["target_free_frames"].get<int>(), 60);
  ASSERT_EQ(pooled["sources"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(pooled["sources"][i]["seed"].get<int>(), 5 + i);
    EXPECT_EQ(pooled["sources"][i]["max_statistic"], alone[i]["max_statistic"]);
  }
  for (const char* filter : {"hmm", "viterbi"}) {
    EXPECT_DOUBLE_EQ(pooled["thresholds"][filter].get<double>(),
                     std::max(alone[0]["thresholds"][filter].get<double>(),
                              alone[1]["thresholds"][filter].get<double>()))
        << filter;
  }
  for (const std::string bad : {"7-3", "1,,2", "x", "4,4", "1,", "0-20000", "-", "1-2-3"}) {
    auto b = RunCommand(kExe + common + " --seeds " + bad + " --out " + dir / "bad.json");
    EXPECT_EQ(b.exit_code, 2) << bad << ": " << b.output;
    EXPECT_THAT(b.output, HasSubstr("--seeds")) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad.json"));
  }
}

// What clutter_calibrated.yaml rests on: with the same camera, engagement and seed, sunlit
// cumulus edges and land cover raise the largest target-free statistic of both filters far
// above the clear sky's (full runs: λ 28-40 and 19-36 against 7.6-9.5, docs/validation.md).
TEST(CalibrateTrainTest, CumulusAndLandCoverNeedHigherThresholdsThanAClearSky) {
  testing::ScratchDir dir("calclutter");
  std::map<std::string, nlohmann::json> cal;
  for (const std::string scene : {"clear_sky", "cumulus", "landcover"}) {
    auto c = RunCommand(kExe + " calibrate --quiet --max-frames 60 --settle 20 --seeds 1 " +
                        "--far-per-frame 1e-6 " + kLibrary + "clutter_" + scene + ".yaml --out " +
                        dir / scene + ".json");
    ASSERT_EQ(c.exit_code, 0) << c.output;
    cal[scene] = ReadJson(dir / scene + ".json")["max_statistic"];
  }
  for (const std::string scene : {"cumulus", "landcover"}) {
    EXPECT_GT(cal[scene]["viterbi"].get<double>(), 2 * cal["clear_sky"]["viterbi"].get<double>())
        << scene;
    EXPECT_GT(cal[scene]["hmm"].get<double>(), cal["clear_sky"]["hmm"].get<double>() + 5) << scene;
  }
}

}  // namespace
}  // namespace daasim
