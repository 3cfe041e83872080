#include "daasim/detector/likelihood.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>

#include "daasim/core/error.h"

namespace daasim::detector {
namespace {

constexpr int kBins = LikelihoodTable::kBins;
using Bins = std::array<double, kBins>;

bool FiniteIn(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// Gamma CDF by the series of the regularised lower incomplete gamma function; used only
// for small arguments (bin 0), where it is exact to rounding.
double GammaCdf(double x, double shape, double scale) {
  if (x <= 0) return 0;
  const double t = x / scale;
  double term = 1.0 / shape, sum = term;
  for (int n = 1; n < 5000; ++n) {
    term *= t / (shape + n);
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return std::min(1.0, std::exp(shape * std::log(t) - t - std::lgamma(shape) + std::log(sum)));
}

double GammaPdf(double x, double shape, double scale) {
  if (x <= 0) return 0;
  const double t = x / scale;
  return std::exp((shape - 1) * std::log(t) - t - std::lgamma(shape)) / scale;
}

// Mass of [lo, hi] by composite Simpson: no cancellation in the far tail, where a CDF
// difference would be rounding noise next to the clutter term.
double GammaMass(double lo, double hi, double shape, double scale) {
  constexpr int kSteps = 32;  // even
  const double h = (hi - lo) / kSteps;
  double s = GammaPdf(lo, shape, scale) + GammaPdf(hi, shape, scale);
  for (int i = 1; i < kSteps; ++i) s += (i % 2 ? 4 : 2) * GammaPdf(lo + i * h, shape, scale);
  return s * h / 3;
}

void Normalise(Bins* p) {
  double total = 0;
  for (double v : *p) total += v;
  for (double& v : *p) v /= total;
}

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

void LikelihoodModel::Validate() const {
  DAASIM_REQUIRE(FiniteIn(background_shape, 1e-3, 1e3), "LikelihoodModel.background_shape",
                 background_shape, "must be finite and > 0");
  DAASIM_REQUIRE(FiniteIn(background_scale_dn, 1e-3, 1e3), "LikelihoodModel.background_scale_dn",
                 background_scale_dn, "must be finite and > 0");
  DAASIM_REQUIRE(
      std::isfinite(background_clutter) && background_clutter > 0 && background_clutter < 1,
      "LikelihoodModel.background_clutter", background_clutter,
      "must be in (0, 1) so that every background bin is > 0");
  DAASIM_REQUIRE(FiniteIn(target_onset_dn, 0, 255), "LikelihoodModel.target_onset_dn",
                 target_onset_dn, "must be in [0, 255]");
  DAASIM_REQUIRE(FiniteIn(target_ramp_dn, 1e-3, 1e3), "LikelihoodModel.target_ramp_dn",
                 target_ramp_dn, "must be finite and > 0");
  DAASIM_REQUIRE(std::isfinite(target_miss) && target_miss >= 0 && target_miss < 1,
                 "LikelihoodModel.target_miss", target_miss, "must be in [0, 1)");
}

LikelihoodTable::LikelihoodTable() { ratios_.fill(1.0); }

LikelihoodTable::LikelihoodTable(const std::array<double, kBins>& ratios) : ratios_(ratios) {
  for (int y = 0; y < kBins; ++y) {
    DAASIM_REQUIRE(std::isfinite(ratios_[y]) && ratios_[y] > 0,
                   "LikelihoodTable.ratio[" + std::to_string(y) + "]", ratios_[y],
                   "likelihood ratio must be finite and > 0");
  }
}

LikelihoodTable LikelihoodTable::Default() { return FromModel(LikelihoodModel{}); }

LikelihoodTable LikelihoodTable::FromModel(const LikelihoodModel& m) {
  m.Validate();
  Bins background, ramp;
  // Bin y holds the continuous mass of [y - 0.5, y + 0.5); bin 0 takes all below 0.5
  // and bin 255 the rest, so the discretised Gamma sums to 1.
  Bins gamma;
  double assigned = 0;
  for (int y = 0; y < kBins - 1; ++y) {
    gamma[y] = y == 0 ? GammaCdf(0.5, m.background_shape, m.background_scale_dn)
                      : GammaMass(y - 0.5, y + 0.5, m.background_shape, m.background_scale_dn);
    assigned += gamma[y];
  }
  gamma[kBins - 1] = std::max(0.0, 1.0 - assigned);
  for (int y = 0; y < kBins; ++y) {
    background[y] = (1 - m.background_clutter) * gamma[y] + m.background_clutter / kBins;
    ramp[y] = 1.0 / (1.0 + std::exp(-(y - m.target_onset_dn) / m.target_ramp_dn));
  }
  Normalise(&ramp);
  Bins ratio;
  for (int y = 0; y < kBins; ++y) {
    const double target = (1 - m.target_miss) * ramp[y] + m.target_miss * background[y];
    ratio[y] = target / background[y];
  }
  return LikelihoodTable(ratio);
}

LikelihoodTable LikelihoodTable::Load(const std::string& path) {
  std::ifstream in(path);
  DAASIM_REQUIRE(in.good(), path, "", "cannot open likelihood table");
  return Load(in, path);
}

LikelihoodTable LikelihoodTable::Load(std::istream& in, const std::string& name) {
  std::array<double, kBins> ratios{};
  std::array<int, kBins> line_of{};  // 0: bin not seen yet
  bool header_seen = false;
  std::string raw;
  int line_no = 0;
  auto where = [&](int line) { return name + ":" + std::to_string(line); };
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      DAASIM_REQUIRE(line == "cmo_value,ratio", where(line_no), line,
                     "likelihood table must start with the header 'cmo_value,ratio'");
      header_seen = true;
      continue;
    }
    const size_t comma = line.find(',');
    DAASIM_REQUIRE(comma != std::string::npos && line.find(',', comma + 1) == std::string::npos,
                   where(line_no), line, "expected two columns 'cmo_value,ratio'");
    const std::string bin_text = Trim(line.substr(0, comma));
    const std::string ratio_text = Trim(line.substr(comma + 1));
    int bin = -1;
    auto [bin_end, bin_err] =
        std::from_chars(bin_text.data(), bin_text.data() + bin_text.size(), bin);
    DAASIM_REQUIRE(
        bin_err == std::errc() && bin_end == bin_text.data() + bin_text.size() && !bin_text.empty(),
        where(line_no), bin_text, "cmo_value must be an integer in 0..255");
    DAASIM_REQUIRE(bin >= 0 && bin < kBins, where(line_no), bin_text,
                   "cmo_value must be an integer in 0..255");
    DAASIM_REQUIRE(line_of[bin] == 0, where(line_no), bin_text,
                   "cmo_value repeated (first at line " + std::to_string(line_of[bin]) + ")");
    // strtod accepts "nan" and "inf": parse, then reject non-finite values by name.
    char* end = nullptr;
    const double r = std::strtod(ratio_text.c_str(), &end);
    DAASIM_REQUIRE(!ratio_text.empty() && end == ratio_text.c_str() + ratio_text.size(),
                   where(line_no), ratio_text, "ratio must be a number");
    DAASIM_REQUIRE(std::isfinite(r), where(line_no), ratio_text, "ratio must be finite");
    DAASIM_REQUIRE(r > 0, where(line_no), ratio_text, "ratio must be > 0");
    ratios[bin] = r;
    line_of[bin] = line_no;
  }
  DAASIM_REQUIRE(header_seen, where(std::max(line_no, 1)), "empty file",
                 "likelihood table must start with the header 'cmo_value,ratio'");
  for (int y = 0; y < kBins; ++y) {
    DAASIM_REQUIRE(line_of[y] != 0, where(line_no), "cmo_value " + std::to_string(y),
                   "likelihood table misses a bin (needs one row per cmo_value 0..255)");
  }
  return LikelihoodTable(ratios);
}

void LikelihoodTable::Save(const std::string& path) const {
  std::ofstream out(path);
  DAASIM_REQUIRE(out.good(), path, "", "cannot write likelihood table");
  Save(out);
  out.flush();
  DAASIM_REQUIRE(out.good(), path, "", "error while writing likelihood table");
}

void LikelihoodTable::Save(std::ostream& out) const {
  out << "cmo_value,ratio\n";
  // 17 significant digits: Load(Save(t)) == t bit for bit.
  char buf[64];
  for (int y = 0; y < kBins; ++y) {
    std::snprintf(buf, sizeof buf, "%d,%.17g\n", y, ratios_[y]);
    out << buf;
  }
}

void LikelihoodTrainingConfig::Validate() const {
  DAASIM_REQUIRE(std::isfinite(laplace_alpha) && laplace_alpha > 0,
                 "LikelihoodTrainingConfig.laplace_alpha", laplace_alpha,
                 "must be finite and > 0 so that every bin is > 0");
  DAASIM_REQUIRE(smoothing_radius >= 0 && smoothing_radius <= 16,
                 "LikelihoodTrainingConfig.smoothing_radius", smoothing_radius, "must be in 0..16");
}

LikelihoodTrainer::LikelihoodTrainer(const LikelihoodTrainingConfig& config) : config_(config) {
  config_.Validate();
}

void LikelihoodTrainer::Add(const Image8& cmo, const Image8& target_mask) {
  DAASIM_REQUIRE(cmo.SameSize(target_mask), "LikelihoodTrainer::Add",
                 ToText(cmo.width()) + "x" + ToText(cmo.height()) + " vs mask " +
                     ToText(target_mask.width()) + "x" + ToText(target_mask.height()),
                 "CMO frame and target mask must have the same size");
  const uint8_t* y = cmo.data();
  const uint8_t* m = target_mask.data();
  for (size_t i = 0; i < cmo.size(); ++i) (m[i] ? target_ : background_)[y[i]] += 1;
}

void LikelihoodTrainer::AddSample(uint8_t cmo_value, bool is_target) {
  (is_target ? target_ : background_)[cmo_value] += 1;
}

std::array<double, kBins> LikelihoodTrainer::Smoothed(const Bins& counts) const {
  Bins with_prior;
  for (int y = 0; y < kBins; ++y) with_prior[y] = counts[y] + config_.laplace_alpha;
  const int r = config_.smoothing_radius;
  Bins out;
  for (int y = 0; y < kBins; ++y) {
    double sum = 0, weight = 0;
    for (int d = -r; d <= r; ++d) {
      const int z = y + d;
      if (z < 0 || z >= kBins) continue;  // truncated kernel, renormalised below
      const double w = r + 1 - std::abs(d);
      sum += w * with_prior[z];
      weight += w;
    }
    out[y] = sum / weight;
  }
  Normalise(&out);
  return out;
}

std::array<double, kBins> LikelihoodTrainer::TargetProbabilities() const {
  return Smoothed(target_);
}
std::array<double, kBins> LikelihoodTrainer::BackgroundProbabilities() const {
  return Smoothed(background_);
}

LikelihoodTable LikelihoodTrainer::Build() const {
  const Bins t = TargetProbabilities(), b = BackgroundProbabilities();
  Bins ratio;
  for (int y = 0; y < kBins; ++y) ratio[y] = t[y] / b[y];
  return LikelihoodTable(ratio);
}

LikelihoodTable TrainLikelihood(const std::vector<Image8>& cmo_frames,
                                const std::vector<Image8>& target_masks,
                                const LikelihoodTrainingConfig& config) {
  DAASIM_REQUIRE(cmo_frames.size() == target_masks.size(), "TrainLikelihood",
                 ToText(cmo_frames.size()) + " frames vs " + ToText(target_masks.size()) + " masks",
                 "needs one target mask per CMO frame");
  LikelihoodTrainer trainer(config);
  for (size_t i = 0; i < cmo_frames.size(); ++i) trainer.Add(cmo_frames[i], target_masks[i]);
  return trainer.Build();
}

}  // namespace daasim::detector
