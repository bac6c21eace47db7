#include "core/csv_writer.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include "core/errors.hpp"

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

std::string incomplete_path(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  return has_ext ? path.substr(0, dot) + ".incomplete" + path.substr(dot) : path + ".incomplete";
}

namespace {

/// True when `path` exists and is not a regular file (a device, a pipe): written in place.
bool special_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

}  // namespace

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& names,
                     std::vector<int> columns)
    : path_(path),
      writing_(special_file(path) ? path : incomplete_path(path)),
      columns_(std::move(columns)) {
  file_ = std::fopen(writing_.c_str(), "w");
  if (!file_) fail("cannot create", errno);
  std::string header = "time";
  for (const std::string& n : names) {
    // RFC 4180: quote names that hold a comma, as Modelica's R.T[1,1] does
    if (n.find_first_of(",\"") == std::string::npos) {
      header += ',' + n;
      continue;
    }
    header += ",\"";
    for (char c : n) header += c == '"' ? std::string("\"\"") : std::string(1, c);
    header += '"';
  }
  header += '\n';
  try {
    if (std::fputs(header.c_str(), file_) == EOF) fail("cannot write", errno);
    flush();
  } catch (const WriteError&) {
    std::fclose(file_);
    if (writing_ != path_) std::remove(writing_.c_str());
    throw;
  }
}

CsvWriter::~CsvWriter() {
  if (!file_) return;
  std::fclose(file_);  // a failure here has nowhere to go: the run has already failed
  if (!committed_ && rows_ == 0 && writing_ != path_) std::remove(writing_.c_str());
}

void CsvWriter::fail(const char* what, int err) {
  throw WriteError(writing_ + ": " + what + ": " + std::strerror(err));
}

void CsvWriter::put(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  line_.append(buf, ec == std::errc() ? end : buf);
}

void CsvWriter::row(double t, const double* y) {
  line_.clear();
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, t, std::chars_format::general, 15);
  line_.append(buf, ec == std::errc() ? end : buf);
  for (int c : columns_) {
    line_.push_back(',');
    put(y[c]);
  }
  line_.push_back('\n');
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size())
    fail("cannot write", errno);
  ++rows_;
  if (std::chrono::steady_clock::now() - last_flush_ >= std::chrono::seconds(1)) flush();
}

void CsvWriter::flush() {
  if (std::fflush(file_) != 0) fail("cannot write", errno);
  last_flush_ = std::chrono::steady_clock::now();
}

void CsvWriter::commit() {
  flush();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail("cannot close", errno);
  committed_ = true;
  if (writing_ != path_ && std::rename(writing_.c_str(), path_.c_str()) != 0)
    throw WriteError(writing_ + ": cannot rename to " + path_ + ": " + std::strerror(errno) +
                     "; the complete result is in " + writing_);
}

}  // namespace flexframe
