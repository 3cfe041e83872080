#pragma once
// A small, strict command-line parser: every flag is declared, unknown flags are errors
// with a suggestion, values are checked where they are read.
//
// Why not CLI11 (Debian libcli11-dev): its errors are its own sentences ("The following
// argument was not expected: --outt"), with no "did you mean --out?" and not in
// daasim::Error's `where: what (got value)` form that every other bad input uses; keeping
// today's wording would mean catching each CLI11 error type and rebuilding the message,
// plus the suggestion search this parser already has — more code than the parser itself
// (≈ 100 lines, tested in tests/app/cli_test.cc).

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace daasim::app {

struct FlagSpec {
  std::string name;        // "--out"
  std::string value_name;  // "DIR"; empty for a switch
  std::string help;
};

class ParsedArgs {
 public:
  const std::vector<std::string>& positional() const { return positional_; }
  bool Has(const std::string& flag) const { return values_.count(flag) > 0; }
  std::optional<std::string> Get(const std::string& flag) const;
  std::string GetString(const std::string& flag, const std::string& fallback) const;
  // Numbers must parse completely and be finite; the range check names the flag.
  double GetDouble(const std::string& flag, double fallback, double min, double max) const;
  int GetInt(const std::string& flag, int fallback, int min, int max) const;

 private:
  friend ParsedArgs ParseArgs(const std::string&, const std::vector<std::string>&,
                              const std::vector<FlagSpec>&, int, int);
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
};

// Parses `args` (after the subcommand) for `command` ("daasim detect"). Accepts
// "--flag value" and "--flag=value". Throws daasim::Error on an unknown flag, a missing
// value, or a positional count outside [min_positional, max_positional].
ParsedArgs ParseArgs(const std::string& command, const std::vector<std::string>& args,
                     const std::vector<FlagSpec>& specs, int min_positional, int max_positional);

// The usage text of a command from its flag specs.
std::string Usage(const std::string& command, const std::string& positional_help,
                  const std::vector<FlagSpec>& specs);

}  // namespace daasim::app
