#include "flexframe/core/text.hpp"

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

}  // namespace flexframe
