#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "daasim/core/error.h"
#include "daasim/surrogate/fit.h"
#include "synthetic_runs.h"

namespace daasim::surrogate {
namespace {

SensorModel Fitted() {
  testing::SyntheticOptions opt;
  opt.runs = 40;
  return FitSensorModel(testing::SyntheticRuns(testing::TrueModel(), opt, 21), {});
}

TEST(SensorModelJsonTest, RoundTripIsIdentical) {
  const SensorModel m = Fitted();
  const std::string text = SensorModelToJson(m);
  const SensorModel back = ParseSensorModel(text);
  EXPECT_TRUE(back == m);
  EXPECT_EQ(SensorModelToJson(back), text);
  // Bit-identical doubles, not just close ones.
  EXPECT_EQ(back.declaration.terms[0].coefficient, m.declaration.terms[0].coefficient);
  EXPECT_EQ(back.diagnostics.calibration, m.diagnostics.calibration);
  EXPECT_NE(text.find("\"version\": 1"), std::string::npos);
}

// Applies `edit` to the JSON of a fitted model and expects ParseSensorModel to throw an
// Error whose where and value are as given.
void ExpectError(const std::function<void(nlohmann::json&)>& edit, const std::string& where,
                 const std::string& value) {
  static const std::string text = SensorModelToJson(Fitted());
  nlohmann::json j = nlohmann::json::parse(text);
  edit(j);
  try {
    ParseSensorModel(j.dump(), "model.json");
    ADD_FAILURE() << "no error for " << where;
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "model.json: " + where) << e.what();
    EXPECT_EQ(e.value(), value) << e.what();
  }
}

TEST(SensorModelJsonTest, BadTextNamesTheKeyAndTheValue) {
  ExpectError([](auto& j) { j["version"] = 2; }, "sensor_model.version", "2");
  ExpectError([](auto& j) { j["format"] = "other"; }, "sensor_model.format", "\"other\"");
  ExpectError([](auto& j) { j["declaration"].erase("intercept"); },
              "sensor_model.declaration.intercept", "");
  ExpectError([](auto& j) { j["declaration"]["intercept"] = "1.5"; },
              "sensor_model.declaration.intercept", "\"1.5\"");
  ExpectError([](auto& j) { j["declaration"]["terms"][2]["feature"] = "jiter"; },
              "sensor_model.declaration.terms[2].feature", "jiter");
  ExpectError([](auto& j) { j["declaration"]["terms"][3]["feature"] = "log_range"; },
              "sensor_model.declaration.terms[3].feature", "\"log_range\"");
  ExpectError([](auto& j) { j["bearing"]["bins"][1]["sigma_v_px"] = -0.5; },
              "sensor_model.bearing.bins[1].sigma_v_px", "-0.5");
  ExpectError([](auto& j) { j["bearing"]["bins"][0]["n"] = 1.5; }, "sensor_model.bearing.bins[0].n",
              "1.5");
  ExpectError([](auto& j) { j["bearing"]["size_bin_edges_px"][1] = 1.0; },
              "sensor_model.bearing.size_bin_edges_px[1]", "1.0");
  {
    auto bins = nlohmann::json::parse(SensorModelToJson(Fitted()))["bearing"]["bins"];
    bins.erase(0);
    ExpectError([](auto& j) { j["bearing"]["bins"].erase(0); }, "sensor_model.bearing.bins",
                bins.dump());
  }
  ExpectError([](auto& j) { j["false_declaration"]["below_horizon"]["rate"] = 1.5; },
              "sensor_model.false_declaration.below_horizon.rate", "1.5");
  ExpectError([](auto& j) { j["diagnostics"]["converged"] = 1; },
              "sensor_model.diagnostics.converged", "1");
  ExpectError([](auto& j) { j = nlohmann::json::array(); }, "sensor_model", "[]");
}

TEST(SensorModelJsonTest, MalformedAndDeeplyNestedTextIsOneError) {
  EXPECT_THROW(ParseSensorModel("{\"version\": 1,"), Error);
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  try {
    ParseSensorModel(deep);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "sensor_model");
    EXPECT_NE(std::string(e.what()).find("nested deeper"), std::string::npos);
  }
}

}  // namespace
}  // namespace daasim::surrogate
