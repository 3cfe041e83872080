// SensorModel <-> JSON. The reader checks every key it takes, so a hand-edited or truncated
// model file fails with the key's path and the value found, not with a wrong model.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "daasim/core/error.h"
#include "daasim/surrogate/sensor_model.h"

namespace daasim::surrogate {

namespace {

using Json = nlohmann::json;
constexpr const char* kFormat = "daasim.surrogate.sensor_model";

Json BinToJson(const BearingBin& b) {
  return {{"n", b.n},
          {"bias_u_px", b.bias_u_px},
          {"bias_v_px", b.bias_v_px},
          {"sigma_u_px", b.sigma_u_px},
          {"sigma_v_px", b.sigma_v_px},
          {"pooled", b.pooled}};
}

Json RateToJson(const FalseDeclarationRate& r) {
  return {{"frames", r.frames}, {"declarations", r.declarations}, {"rate", r.rate}};
}

// A JSON value with its path, for errors that name the key.
class Node {
 public:
  Node(const Json& j, std::string path) : j_(j), path_(std::move(path)) {}

  Node operator[](const char* key) const {
    Require(j_.is_object(), "must be an object");
    const auto it = j_.find(key);
    const std::string path = path_ + "." + key;
    if (it == j_.end()) throw Error("missing key", "", path);
    return Node(*it, path);
  }
  std::vector<Node> Items() const {
    Require(j_.is_array(), "must be an array");
    std::vector<Node> out;
    for (size_t i = 0; i < j_.size(); ++i) {
      out.emplace_back(j_[i], path_ + "[" + std::to_string(i) + "]");
    }
    return out;
  }
  double Number() const {
    Require(j_.is_number(), "must be a number");
    const double v = j_.get<double>();
    Require(std::isfinite(v), "must be finite");
    return v;
  }
  double NonNegative() const {
    const double v = Number();
    Require(v >= 0, "must be >= 0");
    return v;
  }
  int64_t Count() const {
    Require(j_.is_number_integer() && j_.get<int64_t>() >= 0, "must be an integer >= 0");
    return j_.get<int64_t>();
  }
  bool Bool() const {
    Require(j_.is_boolean(), "must be true or false");
    return j_.get<bool>();
  }
  std::string String() const {
    Require(j_.is_string(), "must be a string");
    return j_.get<std::string>();
  }
  const std::string& path() const { return path_; }
  void Require(bool ok, const char* what) const {
    if (!ok) throw Error(what, j_.dump(), path_);
  }

 private:
  const Json& j_;
  std::string path_;
};

BearingBin ParseBin(const Node& n) {
  BearingBin b;
  b.n = n["n"].Count();
  b.bias_u_px = n["bias_u_px"].Number();
  b.bias_v_px = n["bias_v_px"].Number();
  b.sigma_u_px = n["sigma_u_px"].NonNegative();
  b.sigma_v_px = n["sigma_v_px"].NonNegative();
  b.pooled = n["pooled"].Bool();
  return b;
}

FalseDeclarationRate ParseRate(const Node& n) {
  FalseDeclarationRate r;
  r.frames = n["frames"].Count();
  r.declarations = n["declarations"].Count();
  r.rate = n["rate"].NonNegative();
  n["rate"].Require(r.rate <= 1, "must be <= 1");
  n["declarations"].Require(r.declarations <= r.frames, "must be <= frames");
  return r;
}

}  // namespace

std::string SensorModelToJson(const SensorModel& m) {
  Json terms = Json::array();
  for (const DeclarationTerm& t : m.declaration.terms) {
    terms.push_back({{"feature", std::string(FeatureName(t.feature))},
                     {"coefficient", t.coefficient},
                     {"standard_error", t.standard_error},
                     {"fitted", t.fitted}});
  }
  Json bins = Json::array();
  for (const BearingBin& b : m.bearing.bins) bins.push_back(BinToJson(b));
  Json calibration = Json::array();
  for (const CalibrationBin& c : m.diagnostics.calibration) {
    calibration.push_back(
        {{"n", c.n}, {"mean_predicted", c.mean_predicted}, {"observed_rate", c.observed_rate}});
  }
  const FitDiagnostics& d = m.diagnostics;
  const Json j = {{"format", kFormat},
                  {"version", m.version},
                  {"declaration",
                   {{"intercept", m.declaration.intercept},
                    {"intercept_standard_error", m.declaration.intercept_standard_error},
                    {"min_size_px", m.declaration.min_size_px},
                    {"terms", terms}}},
                  {"bearing",
                   {{"size_bin_edges_px", m.bearing.size_bin_edges_px},
                    {"bins", bins},
                    {"pooled", BinToJson(m.bearing.pooled)}}},
                  {"false_declaration",
                   {{"above_horizon", RateToJson(m.false_declaration.above_horizon)},
                    {"below_horizon", RateToJson(m.false_declaration.below_horizon)}}},
                  {"diagnostics",
                   {{"n", d.n},
                    {"n_declared", d.n_declared},
                    {"log_likelihood", d.log_likelihood},
                    {"null_log_likelihood", d.null_log_likelihood},
                    {"iterations", d.iterations},
                    {"converged", d.converged},
                    {"calibration", calibration}}}};
  return j.dump(2) + "\n";
}

SensorModel ParseSensorModel(std::string_view text, const std::string& where) {
  const std::string root = where.empty() ? "sensor_model" : where + ": sensor_model";
  // The format nests 4 deep; a deeper document is not a model (and is refused before
  // nlohmann's recursive copy or dump could overflow the stack on it).
  constexpr int kMaxDepth = 8;
  const Json::parser_callback_t bound = [&](int depth, Json::parse_event_t e, Json&) {
    if ((e == Json::parse_event_t::object_start || e == Json::parse_event_t::array_start) &&
        depth >= kMaxDepth) {
      throw Error("not a sensor model: nested deeper than " + std::to_string(kMaxDepth), "", root);
    }
    return true;
  };
  Json j;
  try {
    j = Json::parse(text.begin(), text.end(), bound);
  } catch (const Json::exception& e) {
    throw Error(std::string("not valid JSON: ") + e.what(), "", root);
  }
  const Node n(j, root);
  const Node format = n["format"];
  format.Require(format.String() == kFormat, "must be \"daasim.surrogate.sensor_model\"");
  SensorModel m;
  const Node version = n["version"];
  version.Require(version.Count() == SensorModel::kVersion,
                  "unsupported version (this build reads version 1)");
  m.version = SensorModel::kVersion;

  const Node d = n["declaration"];
  m.declaration.intercept = d["intercept"].Number();
  m.declaration.intercept_standard_error = d["intercept_standard_error"].NonNegative();
  m.declaration.min_size_px = d["min_size_px"].Number();
  d["min_size_px"].Require(m.declaration.min_size_px > 0, "must be > 0");
  for (const Node& t : d["terms"].Items()) {
    DeclarationTerm term;
    term.feature = ParseFeature(t["feature"].String(), t.path() + ".feature");
    for (const DeclarationTerm& other : m.declaration.terms) {
      t["feature"].Require(other.feature != term.feature, "listed twice");
    }
    term.coefficient = t["coefficient"].Number();
    term.standard_error = t["standard_error"].NonNegative();
    term.fitted = t["fitted"].Bool();
    m.declaration.terms.push_back(term);
  }

  const Node b = n["bearing"];
  for (const Node& e : b["size_bin_edges_px"].Items()) {
    const double v = e.Number();
    e.Require(v > 0, "must be > 0");
    e.Require(m.bearing.size_bin_edges_px.empty() || v > m.bearing.size_bin_edges_px.back(),
              "must be greater than the edge before it");
    m.bearing.size_bin_edges_px.push_back(v);
  }
  for (const Node& bin : b["bins"].Items()) m.bearing.bins.push_back(ParseBin(bin));
  b["bins"].Require(m.bearing.bins.size() == m.bearing.size_bin_edges_px.size() + 1,
                    "must hold one bin more than size_bin_edges_px has edges");
  m.bearing.pooled = ParseBin(b["pooled"]);

  const Node f = n["false_declaration"];
  m.false_declaration.above_horizon = ParseRate(f["above_horizon"]);
  m.false_declaration.below_horizon = ParseRate(f["below_horizon"]);

  const Node g = n["diagnostics"];
  FitDiagnostics& diag = m.diagnostics;
  diag.n = g["n"].Count();
  diag.n_declared = g["n_declared"].Count();
  diag.log_likelihood = g["log_likelihood"].Number();
  diag.null_log_likelihood = g["null_log_likelihood"].Number();
  const Node iterations = g["iterations"];
  iterations.Require(iterations.Count() <= 1000000, "must be <= 1000000");
  diag.iterations = static_cast<int>(iterations.Count());
  diag.converged = g["converged"].Bool();
  for (const Node& c : g["calibration"].Items()) {
    diag.calibration.push_back(
        {c["n"].Count(), c["mean_predicted"].Number(), c["observed_rate"].Number()});
  }
  return m;
}

}  // namespace daasim::surrogate
