#include "daasim/scenarios/scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

namespace daasim::scenarios {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// The message of the daasim::Error that `load` throws ("" when it throws none).
std::string MessageOf(const std::function<void()>& load) {
  try {
    load();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string ErrorOf(const std::string& yaml) {
  return MessageOf([&] { LoadScenarioString(yaml, "s.yaml"); });
}

std::string FileErrorOf(const std::string& path) {
  return MessageOf([&] { LoadScenarioFile(path); });
}

TEST(ScenarioTest, EveryShippedScenarioLoadsAndValidates) {
  int n = 0;
  for (const auto& e :
       fs::directory_iterator(std::string(DAASIM_SOURCE_DIR) + "/scenarios/library")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const ScenarioConfig c = LoadScenarioFile(e.path().string());
    EXPECT_EQ(c.name, e.path().stem().string()) << "name matches the file";
    EXPECT_GT(c.NumFrames(), 10);
    EXPECT_TRUE(fs::exists(IntruderModelPath(c)));
    ++n;
  }
  EXPECT_GE(n, 12);
}

TEST(ScenarioTest, DefaultsRoundTripThroughTheEmittedFile) {
  ScenarioConfig d = DefaultScenario();
  d.scene.clouds.push_back({});
  d.scene.clouds[1].coverage = 0.123456789;
  d.sim.jitter.level = sim::JitterLevel::kExtreme;
  const std::string text = EmitScenario(d);
  const ScenarioConfig back = LoadScenarioString(text, "emitted.yaml");
  EXPECT_EQ(EmitScenario(back), text);
  EXPECT_EQ(back.scene.clouds[1].coverage, 0.123456789);
  EXPECT_EQ(back.sim.encounter.time_to_cpa_s, d.sim.encounter.time_to_cpa_s);
}

TEST(ScenarioTest, PresetAppliesBeforeTheFilesOtherKeys) {
  const ScenarioConfig c = LoadScenarioString(
      "engagement:\n  encounter:\n    intruder_speed_mps: 30\nengagement_preset: paper2_head_on\n",
      "s.yaml");
  const sim::SimConfig p2 = sim::PresetEngagement("paper2_head_on");
  EXPECT_EQ(c.sim.encounter.intruder_speed_mps, 30);  // the file's key wins
  EXPECT_EQ(c.sim.encounter.ownship_heading_deg, p2.encounter.ownship_heading_deg);
}

TEST(ScenarioTest, CameraPresetSetsTheCameraAndTheFilesKeysOverrideIt) {
  const ScenarioConfig c = LoadScenarioString(
      "camera:\n  width: 1224\n  preset: aot\nengagement:\n  frame_rate_hz: 5\n", "s.yaml");
  EXPECT_EQ(c.sim.camera.preset, "aot");
  EXPECT_EQ(c.sim.camera.width, 1224);  // the file's key wins, before or after the preset
  EXPECT_EQ(c.sim.camera.height, 2048);
  EXPECT_EQ(c.sim.camera.fov_h_deg, 67.8);
  EXPECT_EQ(c.sim.camera.fov_v_deg, 56.8);
  EXPECT_EQ(c.sim.frame_rate_hz, 5);
  EXPECT_EQ(c.scene.sensor.vignetting, 1);
  const ScenarioConfig p = LoadScenarioString("camera: {preset: paper}\n", "s.yaml");
  const ScenarioConfig d = DefaultScenario();
  EXPECT_EQ(p.sim.camera.width, d.sim.camera.width);
  EXPECT_EQ(p.sim.camera.fov_h_deg, d.sim.camera.fov_h_deg);
  EXPECT_EQ(p.sim.frame_rate_hz, d.sim.frame_rate_hz);
  EXPECT_EQ(p.scene.sensor.vignetting, d.scene.sensor.vignetting);
  const ScenarioConfig s = LoadScenarioString("camera: {preset: small_uas, k1: -0.1}\n", "s.yaml");
  EXPECT_EQ(s.sim.camera.width, 1640);
  EXPECT_EQ(s.sim.camera.k1, -0.1);
  // AOT's 0.48 mrad/px: the field over the pixels (0.549 mrad/px at the centre, 1/fx).
  const sim::CameraConfig a = LoadScenarioString("camera: {preset: aot}\n", "s.yaml").sim.camera;
  EXPECT_NEAR(a.fov_h_deg * M_PI / 180 / a.width * 1e3, 0.48, 0.005);
}

// The camera, traffic, birds, jitter and gyro keys sit at the top level of a file, their
// fields inside sim's engagement: validated once (sim's check), an error names the key a
// user wrote, in one line.
TEST(ScenarioTest, TopLevelEngagementKeysAreCheckedOnceUnderTheirOwnNames) {
  const auto one_line = [](const std::string& yaml) {
    const std::string e = ErrorOf(yaml);
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_EQ(e.find("engagement."), std::string::npos) << e;
    return e;
  };
  EXPECT_EQ(one_line("camera:\n  mount: {pitch_deg: 95}\n"),
            "s.yaml: camera.mount.pitch_deg: must be within [-90, 90] (got 95)");
  EXPECT_THAT(one_line("camera:\n  k1: -1.2\n"),
              ::testing::StartsWith("s.yaml: camera.k1: radial "));
  EXPECT_EQ(one_line("jitter: {level: custom, min_px: 3, max_px: 1}\n"),
            "s.yaml: jitter.max_px: must be >= min_px (got 1)");
  EXPECT_EQ(one_line("gyro: {time_offset_s: 0.5}\n"),
            "s.yaml: gyro.time_offset_s: must be shorter than one frame interval (0.06666666667 "
            "s) (got 0.5)");
  EXPECT_EQ(one_line("traffic:\n  - {id: 3}\n  - {id: 3}\n"),
            "s.yaml: traffic[1].id: duplicate object id (got 3)");
  // A key of the engagement itself keeps its path.
  EXPECT_EQ(ErrorOf("engagement: {tti_window_s: 1.0e+9}\n"),
            "s.yaml: engagement.tti_window_s: needs more than 1e6 history steps; use a larger step "
            "(got 1000000000)");
  // A top-level key checked against an engagement key names both as written.
  EXPECT_EQ(ErrorOf("jitter: {level: extreme, model: band_limited, vibration_hz: 15}\n"),
            "s.yaml: jitter.vibration_hz: aliases with engagement.frame_rate_hz = 15 (too close "
            "to a multiple of it) (got 15)");
}

TEST(ScenarioTest, BadCameraInputIsOneLine) {
  EXPECT_EQ(ErrorOf("camera:\n  preset: gopro\n"),
            "s.yaml:2:11: camera.preset: unknown camera preset; expected one of paper, aot, "
            "small_uas (got gopro)");
  // The radius map folds back before it reaches the image corner: one line naming the
  // key(s) and value(s) and the limit for this camera.
  EXPECT_EQ(ErrorOf("camera:\n  k1: -1.2\n"),
            "s.yaml: camera.k1: radial distortion r -> r (1 + k1 r^2 + k2 r^4) must increase out "
            "to the image corner (r_d = 0.600438): expected k1 > -0.410922 for this camera (k2 = "
            "0) (got -1.2)");
  // -0.5 keeps the slope positive out to r = r_d (the old check passed it) but no ray
  // reaches the corner; a value just inside the limit loads.
  EXPECT_THAT(ErrorOf("camera:\n  k1: -0.5\n"), HasSubstr("camera.k1: "));
  EXPECT_EQ(ErrorOf("camera:\n  k1: -0.410922\n"), "");
  EXPECT_THAT(ErrorOf("camera:\n  k1: -0.410923\n"), HasSubstr("expected k1 > -0.410922"));
  // A k1 the paper's narrow field takes folds AOT's wider one.
  EXPECT_EQ(ErrorOf("camera:\n  k1: -0.3\n"), "");
  EXPECT_THAT(ErrorOf("camera:\n  preset: aot\n  k1: -0.3\n"),
              HasSubstr("camera.k1: radial distortion r -> r (1 + k1 r^2 + k2 r^4) must increase "
                        "out to the image corner (r_d = 0.862497): expected k1 > -0.19915"));
  EXPECT_THAT(ErrorOf("camera:\n  k2: -3\n"),
              HasSubstr("camera.k2: radial distortion r -> r (1 + k1 r^2 + k2 r^4) must "));
  EXPECT_THAT(ErrorOf("camera:\n  k2: -3\n"), HasSubstr("expected k2 > -0.630256 for this camera "
                                                        "(k1 = 0) (got -3)"));
  EXPECT_EQ(ErrorOf("camera:\n  k2: -0.630255\n"), "");
  EXPECT_THAT(ErrorOf("camera:\n  k1: 0.1\n  k2: -3\n"),
              HasSubstr("camera.k1/k2: radial distortion r -> r (1 + k1 r^2 + k2 r^4) must "));
  EXPECT_THAT(ErrorOf("camera:\n  k1: 0.1\n  k2: -3\n"),
              HasSubstr("expected k1 > 1.07105 with this k2, or k2 > -0.812643 with this k1 (got "
                        "k1 = 0.1, k2 = -3)"));
  EXPECT_EQ(ErrorOf("camera:\n  k1: 0.1\n  k2: -0.812642\n"), "");
  EXPECT_THAT(ErrorOf("camera:\n  k1: .nan\n"), HasSubstr("camera.k1"));
  EXPECT_THAT(ErrorOf("camera:\n  preset: [aot]\n"), HasSubstr("camera.preset"));
  EXPECT_THAT(ErrorOf("scene:\n  sensor:\n    auto_exposure: {min_exposure: 2, max_exposure: 1}\n"),
              HasSubstr("auto_exposure.max_exposure"));
  EXPECT_THAT(ErrorOf("scene:\n  sensor:\n    auto_exposure: {percentile: 1}\n"),
              HasSubstr("auto_exposure.percentile"));
}

TEST(ScenarioTest, BadInputNamesFileLineAndKeyPath) {
  EXPECT_EQ(ErrorOf("jitter:\n  levle: low\n"),
            "s.yaml:2:3: jitter: unknown key (did you mean 'level'?) (got levle)");
  EXPECT_THAT(
      ErrorOf("jitter:\n  level: huge\n"),
      HasSubstr("s.yaml:2:10: jitter.level: expected one of none|low|moderate|extreme|custom"));
  EXPECT_THAT(ErrorOf("camera:\n  fov_h_deg: 180\n"),
              HasSubstr("s.yaml:2:14: camera.fov_h_deg: expected a value in (0, 180) (got 180)"));
  EXPECT_THAT(ErrorOf("engagement:\n  frame_rate_hz: 0\n"), HasSubstr("engagement.frame_rate_hz"));
  EXPECT_THAT(ErrorOf("engagement:\n  encounter:\n    ownship_speed_mps: -3\n"),
              HasSubstr("s.yaml:3:24: engagement.encounter.ownship_speed_mps"));
  EXPECT_THAT(ErrorOf("seed: [1, 2]\n"), HasSubstr("seed: expected an integer (got a list)"));
  EXPECT_THAT(ErrorOf("engagement_preset: paper9\n"), HasSubstr("s.yaml:1:20: engagement_preset"));
  EXPECT_THAT(ErrorOf("intruder:\n  airframe: blimp\n"), HasSubstr("blimp"));
  EXPECT_THAT(ErrorOf("engagement:\n  trajectory: waypoints\n"), HasSubstr("s.yaml"));
  EXPECT_THAT(ErrorOf("scene:\n  atmosphere: {visibility_km: 0}\n"),
              HasSubstr("scene.atmosphere.visibility_km"));
}

// The schema admitted any bias >= 0 and HmmConfig::Validate then refused it under its own
// name (HmmConfig.patch_bias_px), not the scenario's key.
TEST(ScenarioTest, HmmValuesTheDetectorRefusesAreRefusedUnderTheirKey) {
  EXPECT_EQ(ErrorOf("detector:\n  hmm:\n    patch_bias_px: 5\n"),
            "s.yaml:3:20: detector.hmm.patch_bias_px: expected a value in [0, 3] (got 5)");
  EXPECT_EQ(
      ErrorOf("detector:\n  hmm:\n    patch_radius: 1\n    patch_bias_px: 2\n"),
      "s.yaml: detector.hmm.patch_bias_px: must be in [0, patch_radius] (patch_radius 1) (got 2)");
  EXPECT_EQ(ErrorOf("detector:\n  hmm:\n    patch_sigma_px: 0.01\n"),
            "s.yaml: detector.hmm.patch_sigma_px: must be 0 (means patch_radius / 2) or in "
            "[0.05, 10] (got 0.01)");
  // The largest bias the schema admits is one the detector takes at the largest radius.
  detector::HmmConfig hmm;
  hmm.patch_radius = detector::kHmmMaxPatchRadius;
  for (const DocRow& r : DocumentScenario()) {
    if (r.key == "detector.hmm.patch_bias_px") hmm.patch_bias_px = r.range.max;
    if (r.key == "detector.hmm.patch_radius") {
      EXPECT_EQ(r.range.max, hmm.patch_radius);
    }
  }
  EXPECT_EQ(hmm.patch_bias_px, detector::kHmmMaxPatchRadius);
  EXPECT_NO_THROW(hmm.Validate());
  EXPECT_EQ(ErrorOf("detector:\n  hmm:\n    patch_radius: 3\n    patch_bias_px: 3\n"), "");
}

// An ifstream reads a folder as empty, and an empty file is the default scenario: `daasim
// run DIR` ran the default and exited 0.
TEST(ScenarioTest, AFolderOrDeviceIsNotAScenarioFile) {
  const std::string dir = std::string(DAASIM_SOURCE_DIR) + "/scenarios/library";
  EXPECT_EQ(FileErrorOf(dir), dir + ": is a directory, expected a scenario YAML file");
  EXPECT_EQ(FileErrorOf("/dev/null"),
            "/dev/null: is not a regular file, expected a scenario YAML file");
}

TEST(ScenarioTest, DeepNestingIsOneLineNotAStackOverflow) {
  const fs::path path = fs::path(::testing::TempDir()) / "scenario_test_deep.yaml";
  {
    std::ofstream f(path);
    f << "detector:\n  hmm: ";
    for (int i = 0; i < 100000; ++i) f << "{a: ";
    f << "\n";
  }
  const std::string e = FileErrorOf(path.string());
  fs::remove(path);
  EXPECT_THAT(e, ::testing::StartsWith(path.string() + ":"));
  EXPECT_THAT(e, HasSubstr("YAML nested more than 500 levels deep"));
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

// A huge value goes into Error::value (which the message cuts), never into its text.
// Found by fuzz/scenario_fuzz: the first engagement_preset picked the preset, the last was
// kept and emitted, so the run's own echo of its inputs did not load back.
TEST(ScenarioTest, ARepeatedKeyIsAnErrorNamingTheSecond) {
  try {
    LoadScenarioString("engagement_preset: paper1_head_on\nengagement_preset: no_such\n", "s.yaml");
    FAIL() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "s.yaml:2:1: key given twice (got engagement_preset)");
  }
  EXPECT_THROW(LoadScenarioString("jitter:\n  level: low\n  level: extreme\n", "s.yaml"), Error);
}

TEST(ScenarioTest, AHugeValueStaysInTheErrorsValue) {
  const std::string huge(1000000, 'x');
  try {
    LoadScenarioString("jitter:\n  level: " + huge + "\n", "s.yaml");
    FAIL() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.value(), huge);
    EXPECT_LT(e.problem().size() + e.where().size(), 200u);
  }
}

TEST(ScenarioTest, KeyReferenceCoversEveryKey) {
  const std::string md = ScenarioDocMarkdown();
  for (const char* key :
       {"`engagement.encounter.encounter_angle_deg`", "`jitter.level`", "`scene.clouds[].coverage`",
        "`detector.hmm.patch_radius`", "`eval.consistent_frames`", "`output.video`"}) {
    EXPECT_THAT(md, HasSubstr(key));
  }
}

}  // namespace
}  // namespace daasim::scenarios

namespace daasim::scenarios {
namespace {

// docs/scenarios.md carries the generated key table; regenerate it with
//   build/release/app/daasim schema --markdown  (between the two marker lines).
TEST(ScenarioTest, DocsKeyTableIsCurrent) {
  std::ifstream f(std::string(DAASIM_SOURCE_DIR) + "/docs/scenarios.md");
  std::stringstream s;
  s << f.rdbuf();
  const std::string doc = s.str();
  const std::string begin = "<!-- BEGIN GENERATED: daasim schema --markdown -->\n";
  const std::string end = "<!-- END GENERATED -->";
  const size_t b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), ScenarioDocMarkdown())
      << "docs/scenarios.md is stale: run scripts/update-docs";
}

}  // namespace
}  // namespace daasim::scenarios

namespace daasim::scenarios {
namespace {

TEST(ScenarioTrafficTest, TrafficAndBirdsKeysLoadIntoSim) {
  const ScenarioConfig c = LoadScenarioFile(std::string(DAASIM_SOURCE_DIR) +
                                            "/scenarios/library/traffic_and_birds.yaml");
  ASSERT_EQ(c.traffic.size(), 1u);
  ASSERT_EQ(c.sim.traffic.size(), 1u);
  EXPECT_EQ(c.sim.traffic[0].id, 2);
  EXPECT_EQ(c.sim.traffic[0].airframe.name, "cessna172");
  EXPECT_EQ(c.sim.traffic[0].encounter_angle_deg, 20);
  EXPECT_EQ(c.sim.birds.count, 12);
  EXPECT_EQ(c.sim.birds.flap_amplitude_deg, 35);
  EXPECT_TRUE(fs::exists(AircraftModelPath(c.traffic[0].aircraft, c.source_dir)));
  EXPECT_TRUE(fs::exists(BirdModelPath(true)));
  EXPECT_TRUE(fs::exists(BirdModelPath(false)));
  // The emitted file loads back to the same traffic.
  const ScenarioConfig back = LoadScenarioString(EmitScenario(c), "emitted.yaml");
  EXPECT_EQ(EmitScenario(back), EmitScenario(c));
  EXPECT_EQ(back.sim.traffic[0].horizontal_miss_m, -100);
}

TEST(ScenarioTrafficTest, BadTrafficAndBirdKeysNameKeyAndValue) {
  auto error = [](const std::string& yaml) {
    try {
      LoadScenarioString(yaml, "t.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error("birds: {count: -2}\n"), HasSubstr("birds.count"));
  EXPECT_THAT(error("birds: {count: -2}\n"), HasSubstr("-2"));
  EXPECT_THAT(error("traffic:\n  - {id: 3}\n  - {id: 3}\n"), HasSubstr("duplicate object id"));
  EXPECT_THAT(error("traffic:\n  - {id: 1}\n"), HasSubstr("traffic[0].id"));
  EXPECT_THAT(error("traffic:\n  - {id: 3, airframe: zeppelin}\n"),
              HasSubstr("traffic[0].airframe"));
  EXPECT_THAT(error("traffic:\n  - {id: 3, model: nope.glb}\n"), HasSubstr("traffic[0].model"));
  EXPECT_THAT(error("traffic:\n  - {id: 3, colour: red}\n"), HasSubstr("unknown key"));
  EXPECT_THAT(error("birds: {along_min_m: 500, along_max_m: 100}\n"),
              HasSubstr("birds.along_max_m"));
  for (const std::string& e :
       {error("birds: {count: -2}\n"), error("traffic:\n  - {id: 3}\n  - {id: 3}\n")})
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(error("traffic:\n  - {id: 3}\nbirds: {count: 4}\n"), "");
}

}  // namespace
}  // namespace daasim::scenarios
