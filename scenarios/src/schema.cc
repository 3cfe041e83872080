#include "daasim/scenarios/schema.h"

// (depthguard.h, and with it the parser's depth limit, came with yaml-cpp 0.7.)
#include <yaml-cpp/depthguard.h>

#include <charconv>
#include <filesystem>

#include "daasim/core/files.h"

namespace daasim::scenarios {
namespace fs = std::filesystem;

std::string Where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string FormatDouble(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, res.ptr);
  // Keep it readable as a float in YAML ("1" would read back the same; that is fine).
  return s;
}

std::string ChoicesText(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : "|") + n;
  return s;
}

bool Range::IsAny() const {
  return min == -std::numeric_limits<double>::infinity() &&
         max == std::numeric_limits<double>::infinity();
}

bool Range::Contains(double v) const {
  if (min_exclusive ? !(v > min) : !(v >= min)) return false;
  if (max_exclusive ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::ToString() const {
  auto text = [](double x) {
    if (std::isinf(x)) return std::string(x > 0 ? "inf" : "-inf");
    return FormatDouble(x);
  };
  const bool open_lo = min_exclusive || std::isinf(min), open_hi = max_exclusive || std::isinf(max);
  return std::string(open_lo ? "(" : "[") + text(min) + ", " + text(max) + (open_hi ? ")" : "]");
}

namespace {
std::string Position(const std::string& name, const YAML::Mark& mark) {
  return name + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}
}  // namespace

std::string ReadTextFile(const std::string& path, const std::string& expected) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  // (An ifstream opens a folder without complaint and reads it as empty, which would run
  // the default scenario.)
  if (fs::is_directory(st)) throw Error("is a directory, expected " + expected, "", path);
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    throw Error("is not a regular file, expected " + expected, "", path);
  }
  return ReadFile(path);
}

YAML::Node LoadYamlString(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw Error("YAML nested more than " + std::to_string(e.depth()) +
                    " levels deep, expected a scenario or sweep file of a few levels",
                "", Position(name, e.mark));
  } catch (const YAML::ParserException& e) {
    throw Error("YAML syntax error: " + e.msg, "", Position(name, e.mark));
  }
}

YAML::Node LoadYamlFile(const std::string& path, const std::string& expected) {
  return LoadYamlString(ReadTextFile(path, expected), path);
}

}  // namespace daasim::scenarios
