#include "daasim/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace daasim {
namespace {

// Longest part of a message shown: a value is a few numbers or a name; what and where
// are our own text and a path or field, which can be longer but are not data.
constexpr size_t kMaxValueChars = 80;
constexpr size_t kMaxTextChars = 400;

// Length of the well-formed UTF-8 sequence at s[i] (its code point in *cp), or 0.
size_t Utf8Sequence(const std::string& s, size_t i, char32_t* cp) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  size_t n;
  char32_t v, min;
  if (c < 0x80) return *cp = c, 1;
  if ((c & 0xE0) == 0xC0) {
    n = 2, v = c & 0x1F, min = 0x80;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3, v = c & 0x0F, min = 0x800;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4, v = c & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    v = (v << 6) | (b(i + k) & 0x3F);
  }
  if (v < min || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF)) return 0;
  *cp = v;
  return n;
}

// Code points that would move the cursor, change the terminal's state or reorder the
// text around them: C0/C1 controls, DEL, line separators and bidirectional controls.
bool IsControl(char32_t cp) {
  return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 ||
         (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069) || cp == 0x200E ||
         cp == 0x200F;
}

// `text` safe for a terminal line (bytes that are not printable UTF-8 as \xNN, control
// code points as \n, \t, \r or \u{NNNN}) and at most `max_chars` characters long; a cut
// ends in "…(N bytes)", N being the whole text's size.
std::string Printable(const std::string& text, size_t max_chars) {
  std::string out;
  size_t chars = 0;
  for (size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const size_t n = Utf8Sequence(text, i, &cp);
    char piece[16];
    size_t width = 1;
    if (n == 0) {
      std::snprintf(piece, sizeof(piece), "\\x%02x", static_cast<unsigned char>(text[i]));
    } else if (cp == '\n' || cp == '\t' || cp == '\r') {
      std::snprintf(piece, sizeof(piece), "\\%c", cp == '\n' ? 'n' : cp == '\t' ? 't' : 'r');
    } else if (cp < 0x80 && IsControl(cp)) {
      std::snprintf(piece, sizeof(piece), "\\x%02x", static_cast<unsigned>(cp));
    } else if (IsControl(cp)) {
      std::snprintf(piece, sizeof(piece), "\\u{%04x}", static_cast<unsigned>(cp));
    } else {
      std::snprintf(piece, sizeof(piece), "%s", text.substr(i, n).c_str());
    }
    if (n == 0 || IsControl(cp)) width = std::char_traits<char>::length(piece);
    if (chars + width > max_chars) {
      return out + "…(" + std::to_string(text.size()) + " bytes)";
    }
    out += piece;
    chars += width;
    i += n == 0 ? 1 : n;
  }
  return out;
}

std::string Format(const std::string& what, const std::string& value, const std::string& where) {
  std::string s;
  if (!where.empty()) s += Printable(where, kMaxTextChars) + ": ";
  s += Printable(what, kMaxTextChars);
  if (!value.empty()) s += " (got " + Printable(value, kMaxValueChars) + ")";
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
