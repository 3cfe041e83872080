#include "daasim/scenarios/schema.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

namespace daasim::scenarios {
namespace {

using ::testing::HasSubstr;

enum class Level { kLow, kHigh };
struct Inner {
  double speed_mps = 20;
  std::vector<double> p = {1, 2, 3};
};
struct Point {
  double x = 0;
};
struct Outer {
  int frames = 10;
  bool video = false;
  std::string name = "demo";
  uint64_t seed = 7;
  Level level = Level::kLow;
  Inner inner;
  std::vector<Point> points = {{1}, {2}};
};

Schema<Outer> MakeSchema() {
  Schema<Inner> inner("inner things");
  inner.Value("speed_mps", &Inner::speed_mps, "m/s", "speed", Range::Positive())
      .Numbers("p", &Inner::p, 3, "m", "a point");
  Schema<Point> point("a point");
  point.Value("x", &Point::x, "m", "x");
  Schema<Outer> s;
  s.Value("frames", &Outer::frames, "", "frame count", Range::AtLeast(1))
      .Value("video", &Outer::video, "", "write video")
      .Value("name", &Outer::name, "", "name")
      .Value("seed", &Outer::seed, "", "seed")
      .Enum("level", &Outer::level, {{"low", Level::kLow}, {"high", Level::kHigh}}, "level")
      .Struct("inner", &Outer::inner, inner)
      .List("points", &Outer::points, point);
  return s;
}

Outer Load(const std::string& text) {
  Outer o;
  MakeSchema().Load(LoadYamlString(text, "t.yaml"), o, {"t.yaml"}, "");
  return o;
}

// The message of the daasim::Error that `load` throws ("" when it throws none).
std::string MessageOf(const std::function<void()>& load) {
  try {
    load();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string ErrorOf(const std::string& text) {
  return MessageOf([&] { Load(text); });
}

TEST(SchemaTest, LoadsPresentKeysAndKeepsDefaults) {
  Outer o = Load("frames: 5\ninner:\n  speed_mps: 3.5\nlevel: high\npoints: [{x: 4}]\n");
  EXPECT_EQ(o.frames, 5);
  EXPECT_DOUBLE_EQ(o.inner.speed_mps, 3.5);
  EXPECT_EQ(o.inner.p, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(o.level, Level::kHigh);
  ASSERT_EQ(o.points.size(), 1u);
  EXPECT_DOUBLE_EQ(o.points[0].x, 4);
  EXPECT_EQ(o.name, "demo");
}

TEST(SchemaTest, ErrorsNameFileLineColumnAndKeyPath) {
  EXPECT_EQ(ErrorOf("frames: 5\ninner:\n  sped_mps: 3\n"),
            "t.yaml:3:3: inner: unknown key (did you mean 'speed_mps'?) (got sped_mps)");
  EXPECT_EQ(ErrorOf("inner:\n  speed_mps: -1\n"),
            "t.yaml:2:14: inner.speed_mps: expected a value in (0, inf) (got -1)");
  EXPECT_EQ(ErrorOf("frames: many\n"), "t.yaml:1:9: frames: expected an integer (got many)");
  EXPECT_THAT(ErrorOf("inner:\n  speed_mps: .nan\n"), HasSubstr("expected a finite number"));
  EXPECT_THAT(ErrorOf("level: hihg\n"),
              HasSubstr("expected one of low|high (did you mean 'high'?)"));
  EXPECT_THAT(ErrorOf("inner:\n  p: [1, 2]\n"), HasSubstr("inner.p: expected a list of 3 numbers"));
  EXPECT_THAT(ErrorOf("points: [{y: 1}]\n"), HasSubstr("points[0]: unknown key"));
  EXPECT_THAT(ErrorOf("frames: [1\n"), HasSubstr("t.yaml:2:1: YAML syntax error"));
}

TEST(SchemaTest, EmittedDefaultsLoadBackToTheSameValues) {
  Outer d;
  d.inner.speed_mps = 0.1;  // needs the shortest round-trip formatting
  d.inner.p = {1e-7, -2.5, 1.0 / 3.0};
  YAML::Emitter out;
  MakeSchema().Emit(out, d);
  Outer back;
  back.inner.speed_mps = 99;
  back.frames = 1;
  MakeSchema().Load(LoadYamlString(out.c_str(), "emitted"), back, {"emitted"}, "");
  EXPECT_EQ(back.inner.speed_mps, 0.1);
  EXPECT_EQ(back.inner.p, d.inner.p);
  EXPECT_EQ(back.frames, d.frames);
  EXPECT_EQ(back.points.size(), 2u);
  EXPECT_THAT(std::string(out.c_str()), HasSubstr("# [m/s] speed"));
}

TEST(SchemaTest, DocumentListsEveryKeyWithDefault) {
  std::vector<DocRow> rows;
  const Outer defaults;
  MakeSchema().Document(rows, defaults, "");
  std::vector<std::string> keys;
  for (const auto& r : rows) keys.push_back(r.key);
  EXPECT_THAT(keys, ::testing::Contains("inner.speed_mps"));
  EXPECT_THAT(keys, ::testing::Contains("points[].x"));
  for (const auto& r : rows) {
    if (r.key == "inner.speed_mps") {
      EXPECT_EQ(r.default_value, "20");
      EXPECT_EQ(r.range.ToString(), "(0, inf)");
      EXPECT_EQ(r.unit, "m/s");
    }
  }
}

// The sweep loader checks values by these fields, so they must say what the loader does.
TEST(SchemaTest, DocumentRowsCarryTypedRangesAndChoices) {
  std::vector<DocRow> rows;
  const Outer defaults;
  MakeSchema().Document(rows, defaults, "");
  std::map<std::string, DocRow> by_key;
  for (const auto& r : rows) by_key[r.key] = r;
  const DocRow& speed = by_key.at("inner.speed_mps");
  EXPECT_EQ(speed.kind, ValueKind::kNumber);
  EXPECT_EQ(speed.range.min, 0);
  EXPECT_TRUE(speed.range.min_exclusive);
  EXPECT_TRUE(std::isinf(speed.range.max));
  const DocRow& frames = by_key.at("frames");
  EXPECT_EQ(frames.kind, ValueKind::kInteger);
  EXPECT_EQ(frames.range.min, 1);
  EXPECT_FALSE(frames.range.min_exclusive);
  EXPECT_EQ(by_key.at("seed").kind, ValueKind::kInteger);
  EXPECT_TRUE(by_key.at("seed").range.IsAny());
  const DocRow& level = by_key.at("level");
  EXPECT_EQ(level.kind, ValueKind::kEnum);
  EXPECT_EQ(level.choices, (std::vector<std::string>{"low", "high"}));
  EXPECT_EQ(level.type, "low|high");
  EXPECT_EQ(by_key.at("video").kind, ValueKind::kBool);
  EXPECT_EQ(by_key.at("name").kind, ValueKind::kString);
  EXPECT_EQ(by_key.at("inner.p").kind, ValueKind::kNumbers);
  EXPECT_EQ(by_key.at("inner").kind, ValueKind::kMap);
  EXPECT_EQ(by_key.at("points").kind, ValueKind::kListOfMaps);
}

std::string YamlFileError(const std::string& path) {
  return MessageOf([&] { LoadYamlFile(path, "a test file"); });
}

// An ifstream opens a folder or a device and reads nothing: that must not pass for an empty
// (all-defaults) file.
TEST(SchemaTest, ReadingAFolderOrDeviceIsAnError) {
  const std::string dir = std::string(DAASIM_SOURCE_DIR) + "/scenarios";
  EXPECT_EQ(YamlFileError(dir), dir + ": is a directory, expected a test file");
  EXPECT_EQ(YamlFileError("/dev/null"), "/dev/null: is not a regular file, expected a test file");
  EXPECT_EQ(YamlFileError(dir + "/no_such.yaml"), dir + "/no_such.yaml: no such file");
  EXPECT_THAT(ReadTextFile(dir + "/studies/jitter.yaml", "a test file"), HasSubstr("grid:"));
}

// yaml-cpp's parser recurses once per level; its depth guard must surface as one line.
TEST(SchemaTest, DeepNestingIsAnErrorNotAStackOverflow) {
  for (const std::string& deep : {std::string(100000, '['), [] {
                                    std::string s;
                                    for (int i = 0; i < 100000; ++i) s += "a: {";
                                    return s;
                                  }()}) {
    try {
      LoadYamlString(deep, "deep.yaml");
      ADD_FAILURE() << "loaded";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::StartsWith("deep.yaml:1:"));
      EXPECT_THAT(e.what(), HasSubstr("YAML nested more than 500 levels deep, expected a "
                                      "scenario or sweep file of a few levels"));
    }
  }
  std::string ok(400, '[');
  ok += std::string(400, ']');
  EXPECT_TRUE(LoadYamlString(ok, "ok.yaml").IsSequence());
}

}  // namespace
}  // namespace daasim::scenarios
