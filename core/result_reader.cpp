// core/result_reader.cpp — read_results(): a CSV or MAT v4 result file back into columns, for
// `flexframe plot` and `flexframe view`.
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

int ResultTable::find(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}

std::vector<int> ResultTable::select(const std::vector<std::string>& patterns) const {
  std::vector<int> out;
  for (const std::string& p : patterns) {
    bool any = false;
    for (std::size_t k = 1; k < names.size(); ++k)
      if (glob_match(p, names[k])) {
        any = true;
        if (std::find(out.begin(), out.end(), static_cast<int>(k)) == out.end())
          out.push_back(static_cast<int>(k));
      }
    if (any) continue;
    // names of the same component, else the first few
    const std::string stem = p.substr(0, p.find_first_of(".*?["));
    std::vector<std::string> hint;
    for (std::size_t k = 1; k < names.size() && hint.size() < 8; ++k)
      if (!stem.empty() && names[k].rfind(stem, 0) == 0) hint.push_back(names[k]);
    for (std::size_t k = 1; k < names.size() && hint.empty() && k <= 8; ++k)
      hint.push_back(names[k]);
    std::string list;
    for (const std::string& h : hint) list += (list.empty() ? "" : ", ") + h;
    throw ParameterError(path + ": no variable matches '" + p + "' (" +
                         std::to_string(names.size() - 1) + " variables, e.g. " + list + ")");
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

[[noreturn]] void bad(const std::string& path, const std::string& why) {
  throw ParameterError(path + ": " + why);
}

ResultTable read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  ResultTable t;
  t.path = path;
  std::string line;
  if (!std::getline(in, line)) bad(path, "is empty; a result file starts with a header line");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  t.names = split_csv_line(line);
  if (t.names.empty() || t.names[0] != "time")
    bad(path, "is not a result file: its header must start with 'time', got '" +
                  t.names[0].substr(0, 40) + "'");
  t.columns.resize(t.names.size());
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::size_t k = 0, at = 0;
    for (; at <= line.size(); ++k) {
      const std::size_t end = std::min(line.find(',', at), line.size());
      if (k >= t.names.size())
        bad(path, "line " + std::to_string(number) + " has more than the header's " +
                      std::to_string(t.names.size()) + " fields");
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
          bad(path, "line " + std::to_string(number) + ", column " + std::to_string(k + 1) + " (" +
                        t.names[k] + "): not a number: '" + field.substr(0, 40) + "'");
      }
      t.columns[k].push_back(v);
      at = end + 1;
    }
    if (k != t.names.size())
      bad(path, "line " + std::to_string(number) + " has " + std::to_string(k) +
                    " fields, the header " + std::to_string(t.names.size()));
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

std::map<std::string, MatMatrix> read_mat_matrices(const std::string& path) {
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
      bad(path, "matrix '" + name + "' claims " + std::to_string(h[1]) + " x " +
                    std::to_string(h[2]) + " values, more than the file holds");
    const std::size_t count = static_cast<std::size_t>(h[1]) * static_cast<std::size_t>(h[2]);
    std::vector<char> raw(count * static_cast<std::size_t>(kBytes[p]));
    in.read(raw.data(), static_cast<std::streamsize>(raw.size()));
    if (static_cast<std::size_t>(in.gcount()) != raw.size())
      bad(path, "ends inside matrix '" + name + "'");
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
  const std::map<std::string, MatMatrix> mats = read_mat_matrices(path);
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
    bad(path, "is a MAT file but not a trajectory (Aclass '" + (ac.empty() ? "" : ac[0]) + "')");
  const bool transposed = ac.size() >= 4 && ac[3] == "binTrans";
  ResultTable t;
  t.path = path;
  t.names = mat_strings(need("name"), transposed);
  const MatMatrix& info = need("dataInfo");
  const std::size_t n = t.names.size();
  if ((transposed ? info.cols : info.rows) != static_cast<std::int32_t>(n) ||
      (transposed ? info.rows : info.cols) < 2)
    bad(path, "dataInfo does not give each of the " + std::to_string(n) + " names its column");
  auto info_at = [&](std::size_t k, int field) {
    const double v = transposed ? info.at(field, static_cast<std::int32_t>(k))
                                : info.at(static_cast<std::int32_t>(k), field);
    if (!(std::abs(v) <= 2147483647.0) || v != std::floor(v))
      bad(path, "dataInfo of " + t.names[k] + " holds " + exact_text(v) + ", not a column");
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
        bad(path, t.names[k] + ": dataInfo column " + std::to_string(signed_col) +
                      " outside data_2's " + std::to_string(width2));
      for (std::int32_t i = 0; i < times; ++i)
        c[static_cast<std::size_t>(i)] = sign * value(data2, static_cast<std::int32_t>(col), i);
    } else if (matrix == 1 && d1 != mats.end() &&
               (transposed ? d1->second.cols : d1->second.rows) >= 1) {
      const std::int32_t width1 = transposed ? d1->second.rows : d1->second.cols;
      if (col < 0 || col >= width1)
        bad(path, t.names[k] + ": dataInfo column " + std::to_string(signed_col) +
                      " outside data_1's " + std::to_string(width1));
      const double v = sign * value(d1->second, static_cast<std::int32_t>(col), 0);
      std::fill(c.begin(), c.end(), v);  // a parameter: constant in time
    } else {
      bad(path, t.names[k] + ": dataInfo names matrix " + std::to_string(matrix) +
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
  return is_mat(path) ? read_mat(path) : read_csv(path);
}

}  // namespace flexframe
