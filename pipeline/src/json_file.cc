#include "daasim/pipeline/json_file.h"

#include <filesystem>
#include <fstream>

#include "daasim/core/error.h"

namespace daasim::pipeline {

std::string ReadInputFile(const std::string& path, const std::string& cannot_open) {
  std::error_code ec;
  // An ifstream opens a directory and then throws from inside the read.
  if (std::filesystem::is_directory(path, ec)) throw Error("is a directory, not a file", "", path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(cannot_open, "", path);
  std::string text;
  char buf[1 << 16];
  while (f.read(buf, sizeof(buf)) || f.gcount() > 0) text.append(buf, f.gcount());
  if (f.bad()) throw Error("read failed", "", path);
  return text;
}

nlohmann::json ParseJson(std::string_view text, const std::string& where) {
  // depth counts the containers already open around the value that starts.
  const nlohmann::json::parser_callback_t bound = [&](int depth, nlohmann::json::parse_event_t e,
                                                      nlohmann::json&) {
    if ((e == nlohmann::json::parse_event_t::object_start ||
         e == nlohmann::json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth) {
      throw Error(
          "not valid JSON: nested deeper than " + std::to_string(kMaxJsonDepth) + " arrays/objects",
          "", where);
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text.begin(), text.end(), bound);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("not valid JSON: ") + e.what(), "", where);
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  return ParseJson(ReadInputFile(path), path);
}

}  // namespace daasim::pipeline
