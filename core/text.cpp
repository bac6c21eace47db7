#include "flexframe/core/text.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace flexframe {

std::string exact_text(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

bool parse_number(const std::string& s, double& v, std::string& why) {
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  v = std::strtod(begin, &end);
  // strtod skips leading blanks; a number is the whole string and nothing else
  if (s.empty() || end != begin + s.size() || std::isspace(static_cast<unsigned char>(s[0]))) {
    why = "is not a number";
    return false;
  }
  // ERANGE on underflow still returns the (subnormal or zero) nearest value, which is valid;
  // on overflow it returns ±HUGE_VAL for a finite literal, which is not what was written
  if (errno == ERANGE && std::isinf(v)) {
    why = "is out of range (a double holds at most ±1.8e308)";
    return false;
  }
  return true;
}

std::string join(const std::vector<std::string>& items, const std::string& sep, std::size_t limit) {
  std::string s;
  for (std::size_t i = 0; i < items.size() && i < limit; ++i) s += (i ? sep : "") + items[i];
  if (items.size() > limit) s += sep + "... (" + std::to_string(items.size() - limit) + " more)";
  return s;
}

namespace {

/// The length of the valid UTF-8 sequence at s[i] (1 to 4), or 0 if none starts there.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const auto cont = [&](std::size_t k) { return i + k < s.size() && (b(k) & 0xC0) == 0x80; };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c >= 0xE0 && c <= 0xEF) {
    if (!cont(1) || !cont(2)) return 0;
    if (c == 0xE0 && b(1) < 0xA0) return 0;  // overlong
    if (c == 0xED && b(1) > 0x9F) return 0;  // UTF-16 surrogates
    return 3;
  }
  if (c >= 0xF0 && c <= 0xF4) {
    if (!cont(1) || !cont(2) || !cont(3)) return 0;
    if (c == 0xF0 && b(1) < 0x90) return 0;  // overlong
    if (c == 0xF4 && b(1) > 0x8F) return 0;  // beyond U+10FFFF
    return 4;
  }
  return 0;
}

}  // namespace

std::string printable(std::string_view s, std::size_t max_bytes) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  const std::size_t n = std::min(s.size(), max_bytes);
  out.reserve(n);
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const std::size_t len = utf8_length(s, i);
    if (len > 1 && i + len > n) break;  // a character cut by the limit
    if (len == 1 && c >= 0x20 && c != 0x7F) {
      out += static_cast<char>(c);
    } else if (len == 2 && c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) {
      const unsigned char c1 = static_cast<unsigned char>(s[i + 1]);  // C1 control U+0080..U+009F
      out += "\\u00";
      out += hex[c1 >> 4];
      out += hex[c1 & 15];
    } else if (len > 1) {
      out.append(s.substr(i, len));
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
      i += 1;
      continue;
    }
    i += len == 0 ? 1 : len;
  }
  if (i < s.size()) out += "... (" + std::to_string(s.size() - i) + " more bytes)";
  return out;
}

}  // namespace flexframe
