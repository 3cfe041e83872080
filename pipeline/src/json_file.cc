#include "daasim/pipeline/json_file.h"

#include "daasim/core/error.h"
#include "daasim/core/files.h"

namespace daasim::pipeline {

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

nlohmann::json ReadJsonFile(const std::string& path) { return ParseJson(ReadFile(path), path); }

}  // namespace daasim::pipeline
