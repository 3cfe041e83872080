// daasim score: scores anyone's detections (CSV frame,x,y,score) against the ground
// truth `daasim export` wrote, with the paper's metrics (detection range and time to
// impact at zero false alarms) and AOT-style encounter metrics (encounter detection rate,
// false alarms per hour). Exit status for CI: 0 when every requirement given by a flag is
// met, 1 when one is not (one line names which), 2 on bad input. Rules: docs/formats.md.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/core/version.h"

namespace daasim::app {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<FlagSpec>& ScoreFlags() {
  static const std::vector<FlagSpec> flags = {
      {"--truth", "DIR", "folder written by daasim export (reads DIR/groundtruth.json)"},
      {"--detections", "FILE.csv", "detections: header frame,x,y,score; any rows per frame"},
      {"--window", "W", "consistent-detection window, successive frames (default 10)"},
      {"--radius", "PX", "match radius around the truth centre, px (default 2)"},
      {"--match", "RULE",
       "extent (default): within max(PX, target half-extent); centre: within PX"},
      {"--threshold", "X", "declaration threshold (default: the lowest with no false alarm)"},
      {"--encounter-range", "M", "encounters: in view and range <= M metres (default 1200)"},
      {"--encounter-hits", "N", "an encounter is detected after N declared frames (default 3)"},
      {"--min-detection-range", "M", "CI: require detection (zero false alarms) at range >= M"},
      {"--min-time-to-impact", "S", "CI: require time to impact at that detection >= S"},
      {"--max-false-alarms-per-hour", "X",
       "CI: require false alarms per hour <= X at the threshold"},
      {"--min-encounter-detection-rate", "R", "CI: require encounter detection rate >= R (0..1)"},
      {"--json", "OUT", "also write the figures as JSON"},
      {"--help", "", "show this help"},
  };
  return flags;
}

struct TruthFrame {
  int frame = 0;
  double t_s = 0;
  bool in_view = false;
  double u = kNaN, v = kNaN;
  double half_extent_px = 0;
  double range_m = kNaN, tti_s = kNaN;
};

struct Truth {
  std::string flight_id;
  std::vector<TruthFrame> frames;
  std::map<int, int> index;  // engagement frame -> position in frames
  double frame_rate_hz = 0;  // of the exported sequence
  int every = 1;
};

double Number(const nlohmann::json& j, const char* key, const std::string& where, bool allow_null) {
  if (!j.contains(key)) throw Error(std::string("missing key '") + key + "'", "", where);
  const auto& v = j[key];
  if (v.is_null() && allow_null) return kNaN;
  if (!v.is_number()) throw Error(std::string("'") + key + "' must be a number", v.dump(), where);
  return v.get<double>();
}

Truth LoadTruth(const std::string& dir) {
  const std::string path = dir + "/groundtruth.json";
  std::ifstream f(path);
  if (!f) throw Error("cannot open file (is --truth a folder written by daasim export?)", "", path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("not valid JSON: ") + e.what(), "", path);
  }
  if (!j.is_object() || !j.contains("samples") || !j["samples"].is_object() ||
      j["samples"].size() != 1) {
    throw Error("expected an object with 'samples' holding exactly one flight", "", path);
  }
  Truth t;
  const auto& flight = j["samples"].begin();
  t.flight_id = flight.key();
  const std::string where = path + ": samples." + t.flight_id;
  const auto& meta = flight.value().value("metadata", nlohmann::json::object());
  t.frame_rate_hz = Number(meta, "frame_rate_hz", where + ".metadata", false);
  if (!(t.frame_rate_hz > 0))
    throw Error("frame_rate_hz must be > 0", ToText(t.frame_rate_hz), where);
  t.every = static_cast<int>(Number(meta, "every", where + ".metadata", false));
  if (!flight.value().contains("entities") || !flight.value()["entities"].is_array()) {
    throw Error("missing array 'entities'", "", where);
  }
  int i = 0;
  for (const auto& e : flight.value()["entities"]) {
    const std::string ew = where + ".entities[" + std::to_string(i++) + "]";
    if (!e.is_object() || !e.contains("blob") || !e.contains("daasim")) {
      throw Error("entity without 'blob' and 'daasim' (not written by daasim export?)", "", ew);
    }
    TruthFrame tf;
    const double frame = Number(e["blob"], "frame", ew + ".blob", false);
    tf.frame = static_cast<int>(frame);
    if (tf.frame != frame || tf.frame < 0)
      throw Error("blob.frame must be an integer >= 0", ToText(frame), ew);
    const auto& d = e["daasim"];
    tf.t_s = Number(d, "t_s", ew + ".daasim", false);
    if (!d.contains("in_view") || !d["in_view"].is_boolean())
      throw Error("daasim.in_view must be a bool", "", ew);
    tf.in_view = d["in_view"].get<bool>();
    tf.range_m = Number(d, "range_m", ew + ".daasim", true);
    tf.tti_s = Number(d, "tti_s", ew + ".daasim", true);
    if (tf.in_view) {
      if (!d.contains("center") || !d["center"].is_array() || d["center"].size() != 2 ||
          !d["center"][0].is_number() || !d["center"][1].is_number()) {
        throw Error("daasim.center must be [x, y] when in view", "", ew);
      }
      tf.u = d["center"][0].get<double>();
      tf.v = d["center"][1].get<double>();
      if (e.contains("bb")) {
        const auto& bb = e["bb"];
        if (!bb.is_array() || bb.size() != 4 || !bb[2].is_number() || !bb[3].is_number()) {
          throw Error("bb must be [left, top, width, height]", bb.dump(), ew);
        }
        const double w = bb[2].get<double>(), h = bb[3].get<double>();
        tf.half_extent_px = 0.5 * std::sqrt(w * w + h * h);
      }
    }
    if (!t.index.emplace(tf.frame, static_cast<int>(t.frames.size())).second) {
      throw Error("frame appears twice", ToText(tf.frame), ew);
    }
    if (!t.frames.empty() && tf.frame <= t.frames.back().frame) {
      throw Error("entities must be in increasing frame order", ToText(tf.frame), ew);
    }
    t.frames.push_back(tf);
  }
  if (t.frames.empty()) throw Error("no frames in the truth", "", where);
  return t;
}

struct Detection {
  double x, y, score;
};

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  size_t b = s.find_first_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b);
}

// Detections per exported frame (by position in truth.frames).
std::vector<std::vector<Detection>> LoadDetections(const std::string& path, const Truth& truth,
                                                   int* rows) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open file", "", path);
  std::vector<std::vector<Detection>> out(truth.frames.size());
  std::string line;
  int n = 0;
  *rows = 0;
  bool header = false;
  while (std::getline(f, line)) {
    ++n;
    const std::string where = path + ":" + std::to_string(n);
    line = Trim(line);
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(Trim(c));
    if (!line.empty() && line.back() == ',') cells.push_back("");
    if (!header) {
      if (cells != std::vector<std::string>{"frame", "x", "y", "score"}) {
        throw Error("header must be frame,x,y,score", line, where);
      }
      header = true;
      continue;
    }
    if (cells.size() != 4) throw Error("expected 4 columns frame,x,y,score", line, where);
    char* end = nullptr;
    const long frame = std::strtol(cells[0].c_str(), &end, 10);
    if (cells[0].empty() || *end != '\0') throw Error("frame must be an integer", cells[0], where);
    double v[3];
    const char* names[3] = {"x", "y", "score"};
    for (int c = 0; c < 3; ++c) {
      v[c] = std::strtod(cells[c + 1].c_str(), &end);
      if (cells[c + 1].empty() || *end != '\0' || !std::isfinite(v[c])) {
        throw Error(std::string(names[c]) + " must be a finite number", cells[c + 1], where);
      }
    }
    auto it = truth.index.find(static_cast<int>(frame));
    if (frame < 0 || frame > std::numeric_limits<int>::max() || it == truth.index.end()) {
      throw Error("frame not in the exported truth (frames " +
                      std::to_string(truth.frames.front().frame) + ".." +
                      std::to_string(truth.frames.back().frame) + " every " +
                      std::to_string(truth.every) + ")",
                  cells[0], where);
    }
    out[it->second].push_back({v[0], v[1], v[2]});
    ++*rows;
  }
  if (!header) throw Error("empty file: expected the header frame,x,y,score", "", path);
  return out;
}

struct Settings {
  int window = 10;
  double radius_px = 2;
  bool match_extent = true;
  std::optional<double> threshold;
  double encounter_range_m = 1200;
  int encounter_hits = 3;
};

struct Encounter {
  int first_frame = 0, last_frame = 0;
  bool detected = false;
  int detection_frame = -1;
  double detection_range_m = kNaN, detection_tti_s = kNaN;
};

struct Result {
  int frames = 0, frames_in_view = 0, detections = 0;
  double hours = 0;
  // Paper: consistent detection at zero false alarms.
  bool consistent = false;
  int detection_frame = -1;
  double detection_t_s = kNaN, detection_range_m = kNaN, detection_tti_s = kNaN;
  double threshold_low = kNaN, threshold_high = kNaN;  // any θ in [low, high) works
  // At the threshold.
  double threshold = kNaN;
  bool threshold_given = false;
  int false_alarms = 0;
  double false_alarms_per_hour = 0;
  int operational_frame = -1;
  double operational_range_m = kNaN, operational_tti_s = kNaN;
  double tracking_fraction = 0;
  std::vector<Encounter> encounters;
  int encounters_detected = 0;
};

Result Score(const Truth& truth, const std::vector<std::vector<Detection>>& dets,
             const Settings& s) {
  const int n = static_cast<int>(truth.frames.size());
  Result r;
  r.frames = n;
  r.hours = n / truth.frame_rate_hz / 3600.0;
  std::vector<double> best_target(n, kNegInf), best_false(n, kNegInf);
  std::vector<std::vector<double>> false_scores(n);
  double max_false = kNegInf;
  int top_matched = 0;
  for (int i = 0; i < n; ++i) {
    const TruthFrame& t = truth.frames[i];
    r.frames_in_view += t.in_view;
    const double radius = s.match_extent ? std::max(s.radius_px, t.half_extent_px) : s.radius_px;
    double top = kNegInf;
    bool top_is_target = false;
    for (const Detection& d : dets[i]) {
      ++r.detections;
      const double dx = d.x - t.u, dy = d.y - t.v;
      const bool matched = t.in_view && std::sqrt(dx * dx + dy * dy) <= radius;
      if (matched) {
        best_target[i] = std::max(best_target[i], d.score);
      } else {
        best_false[i] = std::max(best_false[i], d.score);
        false_scores[i].push_back(d.score);
        max_false = std::max(max_false, d.score);
      }
      if (d.score > top) {  // the first of equal scores is the frame's estimate
        top = d.score;
        top_is_target = matched;
      }
    }
    top_matched += t.in_view && top_is_target;
  }
  r.tracking_fraction =
      r.frames_in_view > 0 ? static_cast<double>(top_matched) / r.frames_in_view : 0;

  // The paper's consistent detection: the first window of W successive frames, all with
  // the target in view, for which a threshold detects the target in every frame with no
  // false alarm in those frames: min(best target) > max(best false). Dated at its end.
  const int w = s.window;
  for (int i = w - 1; i < n && !r.consistent; ++i) {
    bool all_in_view = true;
    double min_target = std::numeric_limits<double>::infinity(), max_f = kNegInf;
    for (int j = i - w + 1; j <= i; ++j) {
      all_in_view &= truth.frames[j].in_view;
      min_target = std::min(min_target, best_target[j]);
      max_f = std::max(max_f, best_false[j]);
    }
    if (all_in_view && min_target > kNegInf && min_target > max_f) {
      const TruthFrame& t = truth.frames[i];
      r.consistent = true;
      r.detection_frame = t.frame;
      r.detection_t_s = t.t_s;
      r.detection_range_m = t.range_m;
      r.detection_tti_s = t.tti_s;
      r.threshold_low = max_f;
      r.threshold_high = min_target;
    }
  }

  // At one threshold: false alarms, operational detection, encounters.
  r.threshold_given = s.threshold.has_value();
  r.threshold = s.threshold ? *s.threshold : max_false;
  auto declared = [&](double score) { return score > r.threshold; };
  for (int i = 0; i < n; ++i) {
    for (double sc : false_scores[i]) r.false_alarms += declared(sc);
  }
  r.false_alarms_per_hour = r.hours > 0 ? r.false_alarms / r.hours : 0;
  int streak = 0;
  for (int i = 0; i < n; ++i) {
    streak = declared(best_target[i]) ? streak + 1 : 0;
    if (r.operational_frame < 0 && streak >= w) {
      const TruthFrame& t = truth.frames[i];
      r.operational_frame = t.frame;
      r.operational_range_m = t.range_m;
      r.operational_tti_s = t.tti_s;
    }
  }
  for (int i = 0; i < n;) {
    auto inside = [&](int j) {
      return truth.frames[j].in_view && truth.frames[j].range_m <= s.encounter_range_m;
    };
    if (!inside(i)) {
      ++i;
      continue;
    }
    Encounter e;
    e.first_frame = truth.frames[i].frame;
    int hits = 0;
    for (; i < n && inside(i); ++i) {
      e.last_frame = truth.frames[i].frame;
      if (declared(best_target[i]) && ++hits == s.encounter_hits) {
        e.detected = true;
        e.detection_frame = truth.frames[i].frame;
        e.detection_range_m = truth.frames[i].range_m;
        e.detection_tti_s = truth.frames[i].tti_s;
      }
    }
    r.encounters_detected += e.detected;
    r.encounters.push_back(e);
  }
  return r;
}

std::string Fmt(const char* f, double v) {
  if (!std::isfinite(v)) return v < 0 ? "-inf" : (v > 0 ? "inf" : "-");
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

nlohmann::ordered_json Num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr;
}

}  // namespace

int ScoreCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim score";
  const ParsedArgs a = ParseArgs(cmd, args, ScoreFlags(), 0, 0);
  if (a.Has("--help")) {
    std::printf("%s", Usage(cmd, "", ScoreFlags()).c_str());
    std::printf(
        "Exit status: 0 requirements met, 1 not met, 2 bad input. Rules: docs/formats.md.\n");
    return 0;
  }
  if (!a.Has("--truth")) throw Error("is required: the folder daasim export wrote", "", "--truth");
  if (!a.Has("--detections")) throw Error("is required: the detections CSV", "", "--detections");
  Settings s;
  s.window = a.GetInt("--window", 10, 1, 100000);
  s.radius_px = a.GetDouble("--radius", 2, 0, 1e6);
  const std::string match = a.GetString("--match", "extent");
  if (match != "extent" && match != "centre" && match != "center") {
    throw Error("expected extent or centre", match, "--match");
  }
  s.match_extent = match == "extent";
  if (a.Has("--threshold")) s.threshold = a.GetDouble("--threshold", 0, -1e300, 1e300);
  s.encounter_range_m = a.GetDouble("--encounter-range", 1200, 0, 1e9);
  s.encounter_hits = a.GetInt("--encounter-hits", 3, 1, 100000);
  const double min_range = a.GetDouble("--min-detection-range", kNaN, 0, 1e9);
  const double min_tti = a.GetDouble("--min-time-to-impact", kNaN, -1e9, 1e9);
  const double max_far = a.GetDouble("--max-false-alarms-per-hour", kNaN, 0, 1e12);
  const double min_edr = a.GetDouble("--min-encounter-detection-rate", kNaN, 0, 1);

  const Truth truth = LoadTruth(a.GetString("--truth", ""));
  int rows = 0;
  const auto dets = LoadDetections(a.GetString("--detections", ""), truth, &rows);
  const Result r = Score(truth, dets, s);
  const double edr = r.encounters.empty()
                         ? kNaN
                         : static_cast<double>(r.encounters_detected) / r.encounters.size();

  // CI requirements.
  std::vector<std::string> unmet;
  char buf[400];
  if (std::isfinite(min_range) && !(r.consistent && r.detection_range_m >= min_range)) {
    std::snprintf(
        buf, sizeof(buf),
        "detection range at zero false alarms %s m < %.6g m (--min-detection-range)",
        r.consistent ? Fmt("%.1f", r.detection_range_m).c_str() : "none (no consistent detection)",
        min_range);
    unmet.push_back(buf);
  }
  if (std::isfinite(min_tti) && !(r.consistent && r.detection_tti_s >= min_tti)) {
    std::snprintf(
        buf, sizeof(buf), "time to impact at detection %s s < %.6g s (--min-time-to-impact)",
        r.consistent ? Fmt("%.2f", r.detection_tti_s).c_str() : "none (no consistent detection)",
        min_tti);
    unmet.push_back(buf);
  }
  if (std::isfinite(max_far) && !(r.false_alarms_per_hour <= max_far)) {
    std::snprintf(buf, sizeof(buf),
                  "false alarms per hour %.4g > %.6g (--max-false-alarms-per-hour)",
                  r.false_alarms_per_hour, max_far);
    unmet.push_back(buf);
  }
  if (std::isfinite(min_edr) && !(std::isfinite(edr) && edr >= min_edr)) {
    std::snprintf(buf, sizeof(buf),
                  "encounter detection rate %s < %.6g (--min-encounter-detection-rate)",
                  std::isfinite(edr) ? Fmt("%.3f", edr).c_str() : "none (no encounter)", min_edr);
    unmet.push_back(buf);
  }

  // The table.
  std::string out;
  auto line = [&](const char* f, auto... v) {
    std::snprintf(buf, sizeof(buf), f, v...);
    out += buf;
  };
  line("daasim score %s: %d frames (%.2f s at %.4g Hz), %d in view, %d detections\n",
       truth.flight_id.c_str(), r.frames, r.frames / truth.frame_rate_hz, truth.frame_rate_hz,
       r.frames_in_view, rows);
  if (s.match_extent) {
    line("  match: within max(%.4g px, target half-extent) of the truth centre\n", s.radius_px);
  } else {
    line("  match: within %.4g px of the truth centre\n", s.radius_px);
  }
  line("  detection at zero false alarms (W = %d): ", s.window);
  if (r.consistent) {
    line("frame %d, t %.2f s, range %.1f m, time to impact %.2f s (thresholds in [%s, %s))\n",
         r.detection_frame, r.detection_t_s, r.detection_range_m, r.detection_tti_s,
         Fmt("%.6g", r.threshold_low).c_str(), Fmt("%.6g", r.threshold_high).c_str());
  } else {
    line("none\n");
  }
  line("  threshold %s (%s)\n", Fmt("%.9g", r.threshold).c_str(),
       r.threshold_given ? "--threshold" : "the lowest with no false alarm");
  line("    false alarms: %d = %.4g per hour over %.4g h\n", r.false_alarms,
       r.false_alarms_per_hour, r.hours);
  if (r.operational_frame >= 0) {
    line(
        "    operational detection (%d successive declared frames): frame %d, range %.1f m, TTI "
        "%.2f s\n",
        s.window, r.operational_frame, r.operational_range_m, r.operational_tti_s);
  } else {
    line("    operational detection (%d successive declared frames): none\n", s.window);
  }
  line(
      "    encounters (in view, range <= %.6g m; detected after %d declared frames): %d, detected "
      "%d",
      s.encounter_range_m, s.encounter_hits, static_cast<int>(r.encounters.size()),
      r.encounters_detected);
  if (std::isfinite(edr)) line(" (rate %.3f)", edr);
  line("\n");
  for (const Encounter& e : r.encounters) {
    line("      frames %d-%d: %s", e.first_frame, e.last_frame, e.detected ? "detected" : "missed");
    if (e.detected)
      line(" at frame %d, range %.1f m, TTI %.2f s", e.detection_frame, e.detection_range_m,
           e.detection_tti_s);
    line("\n");
  }
  line("  tracking (top detection matched): %.1f%% of in-view frames\n", 100 * r.tracking_fraction);
  std::printf("%s", out.c_str());

  if (auto path = a.Get("--json")) {
    nlohmann::ordered_json j;
    j["software"] = {{"name", "daasim"}, {"version", Version()}};
    j["flight_id"] = truth.flight_id;
    j["frames"] = r.frames;
    j["frames_in_view"] = r.frames_in_view;
    j["detections"] = rows;
    j["hours"] = r.hours;
    j["settings"] = {{"window", s.window},
                     {"radius_px", s.radius_px},
                     {"match", s.match_extent ? "extent" : "centre"},
                     {"encounter_range_m", s.encounter_range_m},
                     {"encounter_hits", s.encounter_hits}};
    j["consistent_detection"] = r.consistent;
    j["detection_frame"] = r.detection_frame;
    j["detection_time_s"] = Num(r.detection_t_s);
    j["detection_range_m"] = Num(r.detection_range_m);
    j["detection_time_to_impact_s"] = Num(r.detection_tti_s);
    j["detection_threshold_low"] = Num(r.threshold_low);
    j["detection_threshold_high"] = Num(r.threshold_high);
    j["threshold"] = Num(r.threshold);
    j["threshold_given"] = r.threshold_given;
    j["false_alarms"] = r.false_alarms;
    j["false_alarms_per_hour"] = r.false_alarms_per_hour;
    j["operational_detection_frame"] = r.operational_frame;
    j["operational_detection_range_m"] = Num(r.operational_range_m);
    j["operational_time_to_impact_s"] = Num(r.operational_tti_s);
    j["tracking_fraction"] = r.tracking_fraction;
    nlohmann::ordered_json enc = nlohmann::ordered_json::array();
    for (const Encounter& e : r.encounters) {
      enc.push_back({{"first_frame", e.first_frame},
                     {"last_frame", e.last_frame},
                     {"detected", e.detected},
                     {"detection_frame", e.detection_frame},
                     {"detection_range_m", Num(e.detection_range_m)},
                     {"detection_time_to_impact_s", Num(e.detection_tti_s)}});
    }
    j["encounters"] = enc;
    j["encounters_detected"] = r.encounters_detected;
    j["encounter_detection_rate"] = Num(edr);
    nlohmann::ordered_json u = nlohmann::ordered_json::array();
    for (const auto& m : unmet) u.push_back(m);
    j["requirements_met"] = unmet.empty();
    j["unmet"] = u;
    WriteFileAtomically(*path, j.dump(2) + "\n");
  }

  if (!unmet.empty()) {
    std::string msg;
    for (const auto& m : unmet) msg += (msg.empty() ? "" : "; ") + m;
    std::fflush(stdout);
    std::fprintf(stderr, "daasim score: FAIL: %s\n", msg.c_str());
    return 1;
  }
  const int required = std::isfinite(min_range) + std::isfinite(min_tti) + std::isfinite(max_far) +
                       std::isfinite(min_edr);
  if (required > 0)
    std::printf("daasim score: PASS (%d requirement%s met)\n", required, required > 1 ? "s" : "");
  return 0;
}

}  // namespace daasim::app
