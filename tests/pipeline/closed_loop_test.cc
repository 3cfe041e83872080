// The closed detect-and-avoid loop (docs/daa.md) end to end: a head-on that is an NMAC
// unequipped is avoided when the detector's alert comes in time and the manoeuvre flies,
// and stays one when the manoeuvre is suppressed; the parametric tier with a perfect
// sensor reaches the manoeuvre's own limit and with no sensor changes nothing; bad
// closed-loop input is one clear error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/daa/kinematic_run.h"
#include "daasim/daa/risk_ratio.h"
#include "daasim/pipeline/parametric_tier.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/surrogate/sensor_model.h"

namespace daasim::pipeline {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The paper's head-on (26 + 25 m/s, zero miss), CPA 16 s after the start: the detectors
// find the UAV at ≈ 460 m, ≈ 9 s before the CPA.
scenarios::ScenarioConfig HeadOn() {
  return scenarios::LoadScenarioString(R"(
name: closed_loop_head_on
engagement_preset: paper1_head_on
engagement: {encounter: {time_to_cpa_s: 16}, duration_s: 20}
jitter: {level: low}
daa: {enabled: true, manoeuvre: {delay_s: 0}}
output: {plots: false}
)",
                                       "head_on.yaml");
}

RunOptions Quiet() {
  RunOptions o;
  o.quiet = true;
  return o;
}

TEST(ClosedLoopTest, ADetectedHeadOnIsAvoidedAndStaysAnNmacWhenTheManoeuvreIsSuppressed) {
  scenarios::ScenarioConfig config = HeadOn();
  const fs::path out = fs::temp_directory_path() / "daasim_closed_loop_test";
  RunOptions options = Quiet();
  options.out_dir = out.string();
  options.force = true;
  const RunResult equipped = RunScenario(config, options);
  ASSERT_TRUE(equipped.daa.enabled);
  const DaaResult& d = equipped.daa;
  EXPECT_TRUE(d.outcome.unequipped.Nmac()) << "the unequipped head-on must be an NMAC";
  ASSERT_TRUE(d.t_trigger_s) << "the detectors never raised a corrective alert";
  ASSERT_TRUE(d.t_manoeuvre_start_s);
  EXPECT_EQ(*d.t_manoeuvre_start_s, *d.t_trigger_s) << "delay 0";
  EXPECT_FALSE(d.outcome.equipped.Nmac()) << "closest " << d.outcome.equipped.min_3d_m << " m";
  EXPECT_GT(d.outcome.equipped.min_3d_m, d.outcome.unequipped.min_3d_m + 100);
  ASSERT_TRUE(d.figures.confirm_range_m);
  EXPECT_GT(*d.figures.confirm_range_m, 200);
  // The alert came before the unequipped NMAC.
  const std::optional<size_t> i = d.outcome.unequipped.AlertIndex("corrective");
  ASSERT_TRUE(i);
  ASSERT_TRUE(d.outcome.unequipped.nmac.alert_lead_s[*i]);
  EXPECT_GT(*d.outcome.unequipped.nmac.alert_lead_s[*i], 3);
  // The outputs: tracks.csv with a confirmed track, summary.json's daa block.
  const std::string tracks = ReadFile((out / "tracks.csv").string());
  EXPECT_THAT(tracks, HasSubstr(",confirmed,"));
  const auto summary = nlohmann::json::parse(ReadFile((out / "summary.json").string()));
  EXPECT_EQ(summary["daa"]["tier"], "image");
  EXPECT_EQ(summary["daa"]["unequipped"]["nmac"]["occurred"], true);
  EXPECT_EQ(summary["daa"]["equipped"]["nmac"]["occurred"], false);
  fs::remove_all(out);

  config.daa.avoid = false;
  const RunResult suppressed = RunScenario(config, Quiet());
  EXPECT_TRUE(suppressed.daa.t_trigger_s) << "the alert still comes";
  EXPECT_FALSE(suppressed.daa.t_manoeuvre_start_s);
  EXPECT_TRUE(suppressed.daa.outcome.equipped.Nmac());
  EXPECT_EQ(suppressed.daa.outcome.equipped.min_3d_m, suppressed.daa.outcome.unequipped.min_3d_m)
      << "no manoeuvre: the equipped run flies the unequipped one";
}

// A sensor model with fixed behaviour: P(declared) = logistic(intercept) in view,
// bearing noise sigma_px, no false declarations.
std::string SensorModelFile(double intercept, double sigma_px, const std::string& name) {
  surrogate::SensorModel m;
  m.declaration.intercept = intercept;
  surrogate::BearingBin b;
  b.n = 100;
  b.sigma_u_px = b.sigma_v_px = sigma_px;
  m.bearing.bins = {b};
  m.bearing.pooled = b;
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << surrogate::SensorModelToJson(m);
  return p.string();
}

TEST(ClosedLoopTest,
     ParametricTierWithAPerfectSensorReachesTheManoeuvresLimitAndWithNoneChangesNothing) {
  scenarios::ScenarioConfig config = HeadOn();
  config.daa.sensor = scenarios::DaaSensor::kParametric;
  // A perfect sensor declares the target in every frame it is in view.
  config.daa.sensor_model_file = SensorModelFile(30, 0.3, "daasim_perfect_sensor.json");
  const RunResult perfect = RunScenario(config, Quiet());
  ASSERT_TRUE(perfect.daa.enabled);
  EXPECT_EQ(perfect.daa.tier, "parametric");
  EXPECT_TRUE(perfect.daa.outcome.unequipped.Nmac());
  ASSERT_TRUE(perfect.daa.t_trigger_s);
  EXPECT_FALSE(perfect.daa.outcome.equipped.Nmac());
  // The limit: the same manoeuvre triggered by the truth at the same time gives the same
  // miss within the bearing noise's effect on the turn direction (none here: dead ahead).
  const sim::SimConfig& sim = config.sim;
  const double t_alert = *perfect.daa.t_trigger_s;
  const daa::ClosedLoopResult truth_alert =
      daa::ClosedLoopKinematic(sim, SimulationSeed(config), config.daa.manoeuvre)
          .Run([&](const sim::FrameTruth& f) -> std::optional<daa::Alert> {
            if (f.t_s + 1e-9 < t_alert) return std::nullopt;
            return daa::TrueThreatAlert(f, "corrective");
          });
  const daa::EncounterOutcome limit =
      daa::ComputeOutcome(truth_alert.samples, daa::DefaultWellClearVolumes());
  EXPECT_NEAR(perfect.daa.outcome.equipped.min_3d_m, limit.min_3d_m, 0.05 * limit.min_3d_m);

  // No sensor: never a declaration, never an alert, the equipped run is the unequipped one.
  config.daa.sensor_model_file = SensorModelFile(-40, 0.3, "daasim_no_sensor.json");
  const RunResult none = RunScenario(config, Quiet());
  EXPECT_FALSE(none.daa.t_trigger_s);
  EXPECT_TRUE(none.daa.outcome.equipped.Nmac());
  EXPECT_EQ(none.daa.outcome.equipped.min_3d_m, none.daa.outcome.unequipped.min_3d_m);
}

// Over encounter-model Monte Carlo: with no sensor the risk ratio is exactly 1, and with a
// perfect one it is the manoeuvre's own limit — the same manoeuvre triggered by the truth
// at the moment the perfect sensor's alert came.
TEST(ClosedLoopTest, RiskRatioIsOneWithoutASensorAndTheManoeuvresLimitWithAPerfectOne) {
  const std::string perfect = SensorModelFile(30, 0.3, "daasim_perfect_sensor_rr.json");
  const std::string none = SensorModelFile(-40, 0.3, "daasim_no_sensor_rr.json");
  std::vector<daa::PairedOutcome> with_none, with_perfect, limit;
  for (int i = 0; i < 60; ++i) {
    scenarios::ScenarioConfig c = scenarios::LoadScenarioFile(
        std::string(DAASIM_SOURCE_DIR) + "/scenarios/library/encounter_model_daa.yaml");
    c.encounter_model.sample = i;
    scenarios::ApplyEncounterModel(&c);
    c.daa.sensor = scenarios::DaaSensor::kParametric;
    c.daa.sensor_model_file = none;
    with_none.push_back(RunScenario(c, Quiet()).daa.outcome);
    c.daa.sensor_model_file = perfect;
    const DaaResult p = RunScenario(c, Quiet()).daa;
    with_perfect.push_back(p.outcome);
    daa::PairedOutcome l = p.outcome;
    if (p.t_trigger_s) {
      const double t_alert = *p.t_trigger_s;
      const daa::ClosedLoopResult truth =
          daa::ClosedLoopKinematic(c.sim, SimulationSeed(c), c.daa.manoeuvre)
              .Run([&](const sim::FrameTruth& f) -> std::optional<daa::Alert> {
                if (f.t_s + 1e-9 < t_alert) return std::nullopt;
                return daa::TrueThreatAlert(f, "corrective");
              });
      l.equipped = daa::ComputeOutcome(truth.samples, daa::DefaultWellClearVolumes());
    }
    limit.push_back(l);
  }
  daa::BootstrapConfig b;
  b.resamples = 200;
  const daa::RiskRatioSummary rr_none = daa::SummarizeRiskRatio(with_none, b);
  ASSERT_TRUE(rr_none.nmac.value) << "the sample needs unequipped NMACs";
  EXPECT_GE(rr_none.nmac.denominator_count, 5);
  EXPECT_EQ(*rr_none.nmac.value, 1.0);
  const daa::RiskRatioSummary rr_perfect = daa::SummarizeRiskRatio(with_perfect, b);
  const daa::RiskRatioSummary rr_limit = daa::SummarizeRiskRatio(limit, b);
  ASSERT_TRUE(rr_perfect.nmac.value && rr_limit.nmac.value);
  EXPECT_LT(*rr_perfect.nmac.value, 1.0) << "a perfect sensor must help";
  EXPECT_NEAR(*rr_perfect.nmac.value, *rr_limit.nmac.value, 0.1);
  RecordProperty("unequipped_nmacs", rr_none.nmac.denominator_count);
  RecordProperty("risk_ratio_perfect", std::to_string(*rr_perfect.nmac.value));
  RecordProperty("risk_ratio_limit", std::to_string(*rr_limit.nmac.value));
}

TEST(ClosedLoopTest, BadClosedLoopInputIsOneErrorNamingTheKey) {
  auto message = [](const std::string& yaml) -> std::string {
    try {
      scenarios::ScenarioConfig c = scenarios::LoadScenarioString(yaml, "bad.yaml");
      RunScenario(c, Quiet());
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_THAT(message("daa: {enabled: true, sources: [sonar]}\nmax_frames: 2\n"),
              HasSubstr("daa.sources"));
  EXPECT_THAT(message("encounter_model: {enabled: true, hmd_bin_factors: [0, 1, 1, 1]}\n"),
              HasSubstr("hmd"));
  EXPECT_THAT(message("daa: {enabled: true, manoeuvre: {turn_rate_deg_s: -3}}\n"),
              HasSubstr("turn_rate_deg_s"));
  const fs::path bad = fs::temp_directory_path() / "daasim_bad_model.txt";
  std::ofstream(bad) << "# labels_initial\n\"A\", \"L\"\n# G_initial\n0 x\n";
  EXPECT_THAT(message("encounter_model: {enabled: true, file: " + bad.string() + "}\n"),
              HasSubstr("daasim_bad_model.txt:"));
}

}  // namespace
}  // namespace daasim::pipeline
