// core/result_reader.cpp — read_results(): a CSV or MAT v4 result file back into columns, for
// `flexframe plot` and `flexframe view`.
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

void ResultTable::index_names() {
  index_.clear();
  index_.reserve(names.size());
  for (std::size_t k = 0; k < names.size(); ++k)
    index_.emplace(names[k], static_cast<int>(k));  // the first of equal names, as the scan
}

int ResultTable::find(const std::string& name) const {
  if (!index_.empty()) {
    const auto it = index_.find(name);
    return it == index_.end() ? -1 : it->second;
  }
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}

std::vector<int> ResultTable::select(const std::vector<std::string>& patterns) const {
  std::vector<bool> chosen(names.size(), false);
  for (const std::string& p : patterns) {
    bool any = false;
    for (std::size_t k = 1; k < names.size(); ++k)
      if (glob_match(p, names[k])) any = chosen[k] = true;
    if (any) continue;
    // names of the same component, else the first few
    const std::string stem = p.substr(0, p.find_first_of(".*?["));
    std::vector<std::string> hint;
    for (std::size_t k = 1; k < names.size() && hint.size() < 8; ++k)
      if (!stem.empty() && names[k].rfind(stem, 0) == 0) hint.push_back(names[k]);
    for (std::size_t k = 1; k < names.size() && hint.empty() && k <= 8; ++k)
      hint.push_back(names[k]);
    std::string list;
    for (const std::string& h : hint) list += (list.empty() ? "" : ", ") + printable(h, 100);
    throw ParameterError(printable(path) + ": no variable matches '" + printable(p) + "' (" +
                         std::to_string(names.size() - 1) + " variables, e.g. " + list + ")");
  }
  std::vector<int> out;
  for (std::size_t k = 1; k < names.size(); ++k)
    if (chosen[k]) out.push_back(static_cast<int>(k));
  return out;
}

namespace {

[[noreturn]] void bad(const std::string& path, const std::string& why) {
  throw ParameterError(printable(path) + ": " + why);
}

/// A CSV line is at most this long: a header of a million names of 60 characters fits, and an
/// input without line breaks (a device, a binary file) ends with a message, not a hang.
constexpr std::size_t kMaxLine = std::size_t{64} << 20;
/// Limits on what a result file names: a million variables (a 20,000-element beam's nodes have
/// 360,000 outputs), each name at most 1,000 bytes (Modelica's longest paths are a few hundred).
constexpr std::size_t kMaxVariables = 1000000, kMaxNameLength = 1000;

/// The next line of `in` without its line break, at most kMaxLine long; false at the end of the
/// file. `ended` says whether a line break ended it (a killed writer's last row has none).
bool read_line(std::istream& in, const std::string& path, long number, std::string& line,
               bool& ended) {
  line.clear();
  ended = false;
  std::streambuf* sb = in.rdbuf();
  for (;;) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) break;
    if (c == '\n') {
      ended = true;
      break;
    }
    if (line.size() == kMaxLine)
      bad(path, "line " + std::to_string(number) + " is longer than " +
                    std::to_string(kMaxLine >> 20) + " MiB: not a result file");
    line.push_back(static_cast<char>(c));
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return ended || !line.empty();
}

/// The names' count and lengths against the limits, before columns are made for them.
void check_names(const std::string& path, const std::vector<std::string>& names) {
  if (names.size() > kMaxVariables)
    bad(path, "has " + std::to_string(names.size()) + " variables, more than the " +
                  std::to_string(kMaxVariables) + " a result file may have");
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k].size() > kMaxNameLength)
      bad(path, "variable " + std::to_string(k + 1) + "'s name is " +
                    std::to_string(names[k].size()) + " bytes long, more than " +
                    std::to_string(kMaxNameLength) + " ('" + printable(names[k], 60) + "')");
}

ResultTable read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  ResultTable t;
  t.path = path;
  std::string line;
  bool ended = false;
  if (!read_line(in, path, 1, line, ended))
    bad(path, "is empty; a result file starts with a header line");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
  // a bound before the split: a quoted name (R.T[1,2]) may hold a comma or two
  if (static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) > 3 * kMaxVariables)
    bad(path, "its header has more than the " + std::to_string(kMaxVariables) +
                  " variables a result file may have");
  t.names = split_csv_line(line);
  check_names(path, t.names);
  if (t.names.empty() || t.names[0] != "time")
    bad(path, "is not a result file: its header must start with 'time', got '" +
                  printable(t.names[0], 40) + "'");
  t.columns.resize(t.names.size());
  const bool is_incomplete = path.find(".incomplete") != std::string::npos;
  long number = 1;
  while (read_line(in, path, number + 1, line, ended)) {
    ++number;
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(t.names.size());
    std::string error;
    std::size_t at = 0;
    while (at <= line.size() && error.empty()) {
      const std::size_t end = std::min(line.find(',', at), line.size());
      const std::size_t k = row.size();
      if (k >= t.names.size()) {
        error = "line " + std::to_string(number) + " has more than the header's " +
                std::to_string(t.names.size()) + " fields";
        break;
      }
      double v = 0.0;
      const char* first = line.data() + at;
      const char* last = line.data() + end;
      const std::string field(first, last);
      if (field == "nan" || field == "-nan") {
        v = std::nan("");
      } else if (field == "inf" || field == "-inf") {
        v = field[0] == '-' ? -HUGE_VAL : HUGE_VAL;
      } else {
        const auto r = std::from_chars(first, last, v);
        if (r.ec != std::errc() || r.ptr != last)
          error = "line " + std::to_string(number) + ", column " + std::to_string(k + 1) + " (" +
                  printable(t.names[k], 80) + "): not a number: '" + printable(field, 40) + "'";
      }
      row.push_back(v);
      at = end + 1;
    }
    if (error.empty() && row.size() != t.names.size())
      error = "line " + std::to_string(number) + " has " + std::to_string(row.size()) +
              " fields, the header " + std::to_string(t.names.size());
    // a writer killed mid-row may have cut it inside a number ("3.14159" of 3.14159265): the
    // last line of an incomplete file without its line break is never a row
    if (error.empty() && !ended && is_incomplete)
      error = "line " + std::to_string(number) + " has no line break";
    if (!error.empty()) {
      // the last line of a file whose writer was killed mid-row has no line break: it is left
      // out, and the rows before it are the result
      if (!ended) {
        t.warnings.push_back(printable(path) + ": its last line (" + std::to_string(number) +
                             ") is cut short, as a run killed while writing leaves it; it is "
                             "left out (" +
                             error + ")");
        break;
      }
      bad(path, error);
    }
    for (std::size_t k = 0; k < row.size(); ++k) t.columns[k].push_back(row[k]);
  }
  return t;
}

/// One MAT v4 matrix: its name, its text (type T = 1) or its numbers as doubles, column-major.
struct MatMatrix {
  std::int32_t rows = 0, cols = 0;
  bool text = false;
  std::vector<double> values;
  double at(std::int32_t r, std::int32_t c) const {
    return values[static_cast<std::size_t>(c) * static_cast<std::size_t>(rows) +
                  static_cast<std::size_t>(r)];
  }
};

std::map<std::string, MatMatrix> read_mat_matrices(const std::string& path,
                                                   std::vector<std::string>& warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  std::map<std::string, MatMatrix> out;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  for (;;) {
    std::int32_t h[5];
    in.read(reinterpret_cast<char*>(h), sizeof h);
    if (in.gcount() == 0) break;
    if (in.gcount() != sizeof h) bad(path, "ends inside a matrix header");
    const std::int32_t type = h[0];
    const int m = type / 1000, p = (type / 10) % 10, kind = type % 10;
    if (type < 0 || type > 9999 || m != 0)
      bad(path, "is not a little-endian MAT v4 file (a big-endian one, or not MAT at all)");
    if ((type / 100) % 10 != 0 || p > 5 || kind > 1 || h[1] < 0 || h[2] < 0 || h[4] < 1 ||
        h[4] > 4096)
      bad(path, "is not a MAT v4 file of full real or text matrices (matrix type " +
                    std::to_string(type) + ")");
    if (h[3] != 0) bad(path, "holds a complex matrix; result files are real");
    std::string name(static_cast<std::size_t>(h[4]), '\0');
    in.read(name.data(), h[4]);
    name.resize(std::strlen(name.c_str()));
    static constexpr int kBytes[6] = {8, 4, 4, 2, 2, 1};
    // what the header claims must be in the file, before anything is allocated for it
    const auto left = static_cast<std::size_t>(std::max<std::streamoff>(size - in.tellg(), 0));
    if (h[1] != 0 && static_cast<std::size_t>(h[2]) > left / static_cast<std::size_t>(kBytes[p]) /
                                                          static_cast<std::size_t>(h[1]))
      bad(path, "matrix '" + printable(name, 60) + "' claims " + std::to_string(h[1]) + " x " +
                    std::to_string(h[2]) + " values, more than the file holds");
    const std::size_t count = static_cast<std::size_t>(h[1]) * static_cast<std::size_t>(h[2]);
    std::vector<char> raw(count * static_cast<std::size_t>(kBytes[p]));
    in.read(raw.data(), static_cast<std::streamsize>(raw.size()));
    if (static_cast<std::size_t>(in.gcount()) != raw.size())
      bad(path, "ends inside matrix '" + printable(name, 60) + "'");
    MatMatrix mm;
    mm.rows = h[1];
    mm.cols = h[2];
    mm.text = kind == 1;
    mm.values.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const char* b = raw.data() + i * static_cast<std::size_t>(kBytes[p]);
      switch (p) {
        case 0:
          std::memcpy(&mm.values[i], b, 8);
          break;
        case 1: {
          float f;
          std::memcpy(&f, b, 4);
          mm.values[i] = f;
          break;
        }
        case 2: {
          std::int32_t v;
          std::memcpy(&v, b, 4);
          mm.values[i] = v;
          break;
        }
        case 3: {
          std::int16_t v;
          std::memcpy(&v, b, 2);
          mm.values[i] = v;
          break;
        }
        case 4: {
          std::uint16_t v;
          std::memcpy(&v, b, 2);
          mm.values[i] = v;
          break;
        }
        default:
          mm.values[i] = static_cast<unsigned char>(*b);
          break;
      }
    }
    out[name] = std::move(mm);
    // data_2 is the last matrix of a result file; what follows it is the column a killed
    // writer had begun (its header counts only the complete ones)
    if (name == "data_2" && in.tellg() < size) {
      warnings.push_back(printable(path) + ": " + std::to_string(size - in.tellg()) +
                         " bytes after data_2 are left out (a run killed while writing leaves "
                         "part of a row there)");
      break;
    }
  }
  return out;
}

/// The strings of a text matrix: one per column when transposed, else one per row, without the
/// trailing blanks and NULs.
std::vector<std::string> mat_strings(const MatMatrix& m, bool transposed) {
  const std::int32_t n = transposed ? m.cols : m.rows, len = transposed ? m.rows : m.cols;
  std::vector<std::string> out(static_cast<std::size_t>(n));
  for (std::int32_t k = 0; k < n; ++k) {
    std::string& s = out[static_cast<std::size_t>(k)];
    for (std::int32_t c = 0; c < len; ++c)
      s += static_cast<char>(transposed ? m.at(c, k) : m.at(k, c));
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  }
  return out;
}

ResultTable read_mat(const std::string& path) {
  std::vector<std::string> warnings;
  const std::map<std::string, MatMatrix> mats = read_mat_matrices(path, warnings);
  auto need = [&](const char* name) -> const MatMatrix& {
    const auto it = mats.find(name);
    if (it == mats.end())
      bad(path, std::string("has no matrix '") + name +
                    "': not a result file in the Dymola layout (Aclass, name, dataInfo, data_2)");
    return it->second;
  };
  const MatMatrix& aclass = need("Aclass");
  const std::vector<std::string> ac = mat_strings(aclass, false);
  if (ac.empty() || ac[0] != "Atrajectory")
    bad(path, "is a MAT file but not a trajectory (Aclass '" +
                  (ac.empty() ? "" : printable(ac[0], 40)) + "')");
  const bool transposed = ac.size() >= 4 && ac[3] == "binTrans";
  ResultTable t;
  t.path = path;
  t.warnings = std::move(warnings);
  t.names = mat_strings(need("name"), transposed);
  check_names(path, t.names);
  const MatMatrix& info = need("dataInfo");
  const std::size_t n = t.names.size();
  if ((transposed ? info.cols : info.rows) != static_cast<std::int32_t>(n) ||
      (transposed ? info.rows : info.cols) < 2)
    bad(path, "dataInfo does not give each of the " + std::to_string(n) + " names its column");
  auto info_at = [&](std::size_t k, int field) {
    const double v = transposed ? info.at(field, static_cast<std::int32_t>(k))
                                : info.at(static_cast<std::int32_t>(k), field);
    if (!(std::abs(v) <= 2147483647.0) || v != std::floor(v))
      bad(path, "dataInfo of " + printable(t.names[k], 80) + " holds " + exact_text(v) +
                    ", not a column");
    return static_cast<long>(v);
  };
  const MatMatrix& data2 = need("data_2");
  const auto d1 = mats.find("data_1");
  // rows of data_2 in time: columns when transposed
  const std::int32_t times = transposed ? data2.cols : data2.rows;
  const std::int32_t width2 = transposed ? data2.rows : data2.cols;
  auto value = [&](const MatMatrix& d, std::int32_t var, std::int32_t time) {
    return transposed ? d.at(var, time) : d.at(time, var);
  };
  t.columns.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const long matrix = info_at(k, 0), signed_col = info_at(k, 1);
    const long col = std::labs(signed_col) - 1;
    const double sign = signed_col < 0 ? -1.0 : 1.0;
    std::vector<double>& c = t.columns[k];
    c.resize(static_cast<std::size_t>(times));
    if (matrix == 2 || (matrix == 0 && k == 0)) {
      if (col < 0 || col >= width2)
        bad(path, printable(t.names[k], 80) + ": dataInfo column " + std::to_string(signed_col) +
                      " outside data_2's " + std::to_string(width2));
      for (std::int32_t i = 0; i < times; ++i)
        c[static_cast<std::size_t>(i)] = sign * value(data2, static_cast<std::int32_t>(col), i);
    } else if (matrix == 1 && d1 != mats.end() &&
               (transposed ? d1->second.cols : d1->second.rows) >= 1) {
      const std::int32_t width1 = transposed ? d1->second.rows : d1->second.cols;
      if (col < 0 || col >= width1)
        bad(path, printable(t.names[k], 80) + ": dataInfo column " + std::to_string(signed_col) +
                      " outside data_1's " + std::to_string(width1));
      const double v = sign * value(d1->second, static_cast<std::int32_t>(col), 0);
      std::fill(c.begin(), c.end(), v);  // a parameter: constant in time
    } else {
      bad(path, printable(t.names[k], 80) + ": dataInfo names matrix " + std::to_string(matrix) +
                    ", which the file does not have");
    }
  }
  if (n == 0 || t.names[0] != "time") bad(path, "its first variable must be 'time'");
  return t;
}

bool is_mat(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".mat";
}

}  // namespace

ResultTable read_results(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    bad(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) bad(path, "is a folder, not a result file");
  const bool mat = is_mat(path);
  // a MAT file is read by its sizes, so it must be a file; CSV may come through a pipe
  if (mat && !S_ISREG(st.st_mode))
    bad(path, "is not a regular file; a MAT result is read from a file (CSV can come from a pipe)");
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode) && !S_ISCHR(st.st_mode))
    bad(path, "is not a file or a pipe");
  ResultTable t = mat ? read_mat(path) : read_csv(path);
  t.index_names();
  return t;
}

}  // namespace flexframe
