#pragma once
// The one exception type for bad input (files, flags, config values). Internal
// invariants use DAASIM_CHECK, which aborts: a broken invariant is a bug, not input.

#include <sstream>
#include <stdexcept>
#include <string>

namespace daasim {

class Error : public std::runtime_error {
 public:
  // what: what is wrong and what is expected ("must be odd and >= 3").
  // value: the offending value as text ("4"); may be empty.
  // where: a file:line:column, a flag ("--threshold-hmm"), a config field
  //        ("CmoConfig.length") or an asset path; may be empty.
  // what() reads "where: what (got value)" and is safe to print: bytes that are not
  // printable UTF-8 appear escaped (\x00, \n, \u{202e}), and a value longer than 80
  // characters is cut ("…(N bytes)"), so binary or huge input never floods a terminal.
  // The accessors below return the parts as given.
  Error(std::string what, std::string value = {}, std::string where = {});

  const std::string& problem() const { return what_; }
  const std::string& value() const { return value_; }
  const std::string& where() const { return where_; }

  // A copy with `where` prefixed: "file.yaml:3:5" + "detector.cmo.length".
  Error WithContext(const std::string& outer_where) const;

 private:
  std::string what_, value_, where_;
};

// Renders any streamable value for Error::value.
template <class T>
std::string ToText(const T& v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Throws daasim::Error(what, value, where) unless `cond` holds.
#define DAASIM_REQUIRE(cond, where, value, what)                                  \
  do {                                                                            \
    if (!(cond)) throw ::daasim::Error((what), ::daasim::ToText(value), (where)); \
  } while (0)

[[noreturn]] void CheckFailed(const char* expr, const char* file, int line);

// Internal invariant; aborts with file:line when broken (in every build type).
#define DAASIM_CHECK(cond)                                         \
  do {                                                             \
    if (!(cond)) ::daasim::CheckFailed(#cond, __FILE__, __LINE__); \
  } while (0)

}  // namespace daasim
