#pragma once
// Reading the JSON files daasim takes as input (groundtruth.json, summary.json,
// calibration.json, ...) without trusting them: every failure is one daasim::Error
// naming the file. nlohmann's DOM is built without recursion, but copying, comparing and
// dump() recurse once per nesting level, so a document nested 150000 deep overflows the
// stack of the first reader that copies a value (a segfault, nothing printed). Nesting
// is therefore bounded at parse time; no daasim file comes near the bound.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace daasim::pipeline {

// At most this many arrays/objects inside one another (the top-level value counts).
inline constexpr int kMaxJsonDepth = 64;

// Parses JSON text; `where` (a path) prefixes every error. Malformed text: "not valid
// JSON: <nlohmann's message>"; nesting deeper than kMaxJsonDepth: "not valid JSON:
// nested deeper than 64 arrays/objects".
nlohmann::json ParseJson(std::string_view text, const std::string& where);

// ParseJson(ReadFile(path), path) (core/files.h: a missing file, a directory, a failed
// read are one Error naming the path).
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace daasim::pipeline
