#include "daasim/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace daasim {
namespace {
std::string Format(const std::string& what, const std::string& value, const std::string& where) {
  std::string s;
  if (!where.empty()) s += where + ": ";
  s += what;
  if (!value.empty()) s += " (got " + value + ")";
  return s;
}
}  // namespace

Error::Error(std::string what, std::string value, std::string where)
    : std::runtime_error(Format(what, value, where)),
      what_(std::move(what)),
      value_(std::move(value)),
      where_(std::move(where)) {}

Error Error::WithContext(const std::string& outer_where) const {
  std::string w = outer_where;
  if (!where_.empty()) w += w.empty() ? where_ : ": " + where_;
  return Error(what_, value_, w);
}

void CheckFailed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "daasim internal error: %s:%d: check failed: %s\n", file, line, expr);
  std::abort();
}

}  // namespace daasim
