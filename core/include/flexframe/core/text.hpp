// flexframe/core/text.hpp — numbers in text: messages, parameter listings and result files.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace flexframe {

/// The shortest decimal that reads back as exactly `v` ("7e+10", "0.11771", "nan", "-inf").
std::string exact_text(double v);

/// Reads a whole string as one number. Accepts what strtod accepts, including "nan", "inf" and
/// subnormals such as 1e-320; on failure returns false and says why in `why` ("is not a number",
/// "is out of range (beyond ±1.8e308)").
bool parse_number(const std::string& s, double& v, std::string& why);

/// The items separated by `sep`; beyond `limit` of them, "... (n more)".
std::string join(const std::vector<std::string>& items, const std::string& sep,
                 std::size_t limit = 1000);

/// `s` made safe to print on a terminal: every control character (C0, DEL and the C1 range,
/// U+0080..U+009F, which terminals read as escape sequences) and every byte that is not part of
/// valid UTF-8 becomes a visible escape (`\x1b`, `\u009b`, `\xff`); a backslash stays as it
/// is. Text beyond `max_bytes` of the input is cut and replaced by "... (N more bytes)". Use it
/// on everything printed that came from a file or a command line: names, descriptions, headers.
std::string printable(std::string_view s, std::size_t max_bytes = 400);

}  // namespace flexframe
