#include "daasim/app/cli.h"

#include <cmath>
#include <cstdlib>

#include "daasim/core/error.h"
#include "daasim/core/suggest.h"

namespace daasim::app {

std::optional<std::string> ParsedArgs::Get(const std::string& flag) const {
  auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string ParsedArgs::GetString(const std::string& flag, const std::string& fallback) const {
  return Get(flag).value_or(fallback);
}

double ParsedArgs::GetDouble(const std::string& flag, double fallback, double min,
                             double max) const {
  auto text = Get(flag);
  if (!text) return fallback;
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  DAASIM_REQUIRE(!text->empty() && *end == '\0' && std::isfinite(v), flag, *text,
                 "expected a finite number");
  DAASIM_REQUIRE(v >= min && v <= max, flag, *text,
                 "expected a value in [" + ToText(min) + ", " + ToText(max) + "]");
  return v;
}

int ParsedArgs::GetInt(const std::string& flag, int fallback, int min, int max) const {
  auto text = Get(flag);
  if (!text) return fallback;
  char* end = nullptr;
  const long v = std::strtol(text->c_str(), &end, 10);
  DAASIM_REQUIRE(!text->empty() && *end == '\0', flag, *text, "expected an integer");
  DAASIM_REQUIRE(v >= min && v <= max, flag, *text,
                 "expected an integer in [" + ToText(min) + ", " + ToText(max) + "]");
  return static_cast<int>(v);
}

ParsedArgs ParseArgs(const std::string& command, const std::vector<std::string>& args,
                     const std::vector<FlagSpec>& specs, int min_positional, int max_positional) {
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  ParsedArgs out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 2 || a.rfind("--", 0) != 0) {
      DAASIM_REQUIRE(a.empty() || a[0] != '-' || a == "-", command, a,
                     "unknown option (flags are spelt --name)" + DidYouMean("-" + a, names));
      out.positional_.push_back(a);
      continue;
    }
    std::string name = a, value;
    bool inline_value = false;
    if (auto eq = a.find('='); eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
      inline_value = true;
    }
    const FlagSpec* spec = nullptr;
    for (const auto& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (!spec) throw Error("unknown flag" + DidYouMean(name, names), name, command);
    if (spec->value_name.empty()) {
      DAASIM_REQUIRE(!inline_value, name, value, "this switch takes no value");
      out.values_[name] = "";
      continue;
    }
    if (!inline_value) {
      DAASIM_REQUIRE(i + 1 < args.size(), name, "",
                     "expects a value " + spec->value_name + " after it");
      value = args[++i];
    }
    out.values_[name] = value;
  }
  const int n = static_cast<int>(out.positional_.size());
  if (n < min_positional) throw Error("missing argument", "", command);
  if (n > max_positional) {
    throw Error("unexpected extra argument", out.positional_[max_positional], command);
  }
  return out;
}

std::string Usage(const std::string& command, const std::string& positional_help,
                  const std::vector<FlagSpec>& specs) {
  std::string s = "usage: " + command + " " + positional_help + " [flags]\n";
  for (const auto& f : specs) {
    std::string left = "  " + f.name + (f.value_name.empty() ? "" : " " + f.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    s += left + " " + f.help + "\n";
  }
  return s;
}

}  // namespace daasim::app
