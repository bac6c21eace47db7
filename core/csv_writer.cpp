#include "core/csv_writer.hpp"

#include <charconv>
#include <stdexcept>

namespace flexframe {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"')
      quoted = !quoted;
    else if (ch == ',' && !quoted)
      out.emplace_back();
    else
      out.back() += ch;
  }
  return out;
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& names,
                     std::vector<int> columns)
    : out_(path), columns_(std::move(columns)) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  out_ << "time";
  for (const std::string& n : names) {
    // RFC 4180: quote names that hold a comma, as Modelica's R.T[1,1] does
    if (n.find_first_of(",\"") == std::string::npos) {
      out_ << ',' << n;
      continue;
    }
    out_ << ",\"";
    for (char c : n) out_ << (c == '"' ? "\"\"" : std::string(1, c));
    out_ << '"';
  }
  out_ << '\n';
}

CsvWriter::~CsvWriter() {
  out_.flush();
}

void CsvWriter::put(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  line_.append(buf, ec == std::errc() ? end : buf);
}

void CsvWriter::row(double t, const double* y) {
  line_.clear();
  put(t);
  for (int c : columns_) {
    line_.push_back(',');
    put(y[c]);
  }
  line_.push_back('\n');
  out_ << line_;
  if (++rows_ % 256 == 0) out_.flush();
}

}  // namespace flexframe
