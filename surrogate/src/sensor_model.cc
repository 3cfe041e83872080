#include "daasim/surrogate/sensor_model.h"

#include <algorithm>
#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/suggest.h"

namespace daasim::surrogate {

FrameFeatures FeaturesOf(const FrameObservation& o) {
  return {o.range_m, o.target_size_px, o.in_view, o.below_horizon, o.jitter_px, o.contrast};
}

std::string_view FeatureName(Feature f) {
  switch (f) {
    case Feature::kLogRange:
      return "log_range";
    case Feature::kLogSize:
      return "log_size";
    case Feature::kJitter:
      return "jitter";
    case Feature::kBelowHorizon:
      return "below_horizon";
    case Feature::kContrast:
      return "contrast";
    case Feature::kPrevDeclared:
      return "prev_declared";
    case Feature::kLogSizeSquared:
      return "log_size_sq";
    case Feature::kPrevDeclaredLogSize:
      return "prev_declared_log_size";
  }
  DAASIM_CHECK(false);
  return "";
}

Feature ParseFeature(std::string_view name, const std::string& where) {
  std::vector<std::string> names;
  for (const Feature f : kKnownFeatures) {
    if (FeatureName(f) == name) return f;
    names.emplace_back(FeatureName(f));
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw Error("unknown feature (one of " + list + ")" + DidYouMean(std::string(name), names),
              std::string(name), where);
}

double FeatureValue(Feature f, const FrameFeatures& x, bool prev_declared, double min_size_px) {
  switch (f) {
    case Feature::kLogRange:
      return std::log(x.range_m);
    case Feature::kLogSize:
      return std::log(std::max(x.target_size_px, min_size_px));
    case Feature::kJitter:
      return x.jitter_px;
    case Feature::kBelowHorizon:
      return x.below_horizon ? 1.0 : 0.0;
    case Feature::kContrast:
      return x.contrast;
    case Feature::kPrevDeclared:
      return prev_declared ? 1.0 : 0.0;
    case Feature::kLogSizeSquared: {
      const double l = std::log(std::max(x.target_size_px, min_size_px));
      return l * l;
    }
    case Feature::kPrevDeclaredLogSize:
      return prev_declared ? std::log(std::max(x.target_size_px, min_size_px)) : 0.0;
  }
  DAASIM_CHECK(false);
  return 0;
}

}  // namespace daasim::surrogate
