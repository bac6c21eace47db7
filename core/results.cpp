#include "flexframe/core/results.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>

#include "flexframe/core/dae.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (ch == '"' && quoted && i + 1 < line.size() && line[i + 1] == '"')
      out.back() += line[++i];  // "" inside quotes is one quote
    else if (ch == '"')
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

bool ends_with_mat(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".mat";
}

}  // namespace

bool glob_match(const std::string& p, const std::string& s) {
  // O(|p|·|s|) at worst: on a mismatch only the last '*' backtracks
  std::size_t i = 0, j = 0, star = std::string::npos, resume = 0;
  while (j < s.size()) {
    if (i < p.size() && (p[i] == '?' || p[i] == s[j])) {
      ++i, ++j;
    } else if (i < p.size() && p[i] == '*') {
      star = i++;
      resume = j;
    } else if (star != std::string::npos) {
      i = star + 1;
      j = ++resume;
    } else {
      return false;
    }
  }
  while (i < p.size() && p[i] == '*') ++i;
  return i == p.size();
}

OutputSelection select_outputs(const Dae& dae, const std::vector<std::string>& patterns,
                               const std::string& what) {
  OutputSelection out;
  std::vector<bool> used(patterns.size(), false);
  for (std::size_t k = 0; k < dae.output_names().size(); ++k) {
    const std::string& n = dae.output_names()[k];
    bool keep = patterns.empty();
    for (std::size_t p = 0; p < patterns.size(); ++p)
      if (glob_match(patterns[p], n)) keep = used[p] = true;
    if (!keep) continue;
    out.names.push_back(n);
    out.variables.push_back(dae.output_variables()[k]);
  }
  for (std::size_t k = 0; k < dae.derived_names().size(); ++k) {  // computed at each row
    const std::string& n = dae.derived_names()[k];
    bool keep = patterns.empty();
    for (std::size_t p = 0; p < patterns.size(); ++p)
      if (glob_match(patterns[p], n)) keep = used[p] = true;
    if (!keep) continue;
    out.names.push_back(n);
    out.variables.push_back(dae.full_size() + static_cast<int>(k));
    out.derived = true;
  }
  for (std::size_t p = 0; p < patterns.size(); ++p) {
    if (used[p]) continue;
    // examples from this model: its first output and its last frame position
    const auto& all = dae.output_names();
    std::string examples = all.empty() ? std::string("(none)") : all.front();
    for (auto n = all.rbegin(); n != all.rend(); ++n)
      if (n->find(".r_0[1]") != std::string::npos) {
        if (*n != examples) examples += ", " + *n;
        break;
      }
    const std::string comma = patterns[p].find(',') != std::string::npos
                                  ? "; patterns are separated by spaces, not commas"
                                  : "";
    throw ParameterError(what + " '" + patterns[p] + "': matches no variable" + comma +
                         "; names in this model look like " + examples +
                         " ('*' matches any run of characters)");
  }
  return out;
}

// ---- the life cycle

namespace {

[[noreturn]] void busy(const std::string& path, const std::string& incomplete) {
  throw WriteError(printable(path) + ": another run is writing it now (its rows go to " +
                   printable(incomplete) +
                   "); wait for that run to end, or give this one another --out");
}

/// flock(LOCK_EX | LOCK_NB): false when another open file holds the lock. A file system without
/// locks (some network ones) counts as unlocked.
bool try_lock(int fd) {
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return true;
  return errno != EWOULDBLOCK;
}

}  // namespace

ResultWriter::ResultWriter(const std::string& path, std::vector<int> columns, bool regular_only,
                           std::size_t row_size)
    : columns_(std::move(columns)), path_(path) {
  for (std::size_t k = 0; k < columns_.size(); ++k)
    if (columns_[k] < 0 || (row_size > 0 && static_cast<std::size_t>(columns_[k]) >= row_size))
      throw ParameterError(printable(path) + ": column " + std::to_string(k + 1) + " reads y[" +
                           std::to_string(columns_[k]) + "], outside y (" +
                           std::to_string(row_size) + " values" +
                           (row_size == 0 ? ": indices start at 0"
                                          : ", indices 0 to " + std::to_string(row_size - 1)) +
                           ")");
  const OutputPath out = resolve_output(path);
  if (out.in_place) {
    if (regular_only)
      throw WriteError(printable(path) +
                       ": a MAT file's header holds its row count, which is known only at the "
                       "end, so it is written to a regular file, not to a pipe, a device or a "
                       "standard stream (CSV can go there)");
    writing_ = path;
    // the program's own standard streams are written through their FILE, so that the rows and
    // the program's messages keep their order and neither overwrites the other
    if (out.stream_fd == 1 || out.stream_fd == 2) {
      file_ = out.stream_fd == 1 ? stdout : stderr;
      borrowed_ = true;
      return;
    }
    // a device or a FIFO: from its start, never appended to (O_APPEND) nor replaced
    const int fd = open_in_place(out);
    file_ = ::fdopen(fd, "wb");
    if (!file_) {
      const int err = errno;
      ::close(fd);
      fail("cannot be opened for writing", err);
    }
    return;
  }
  target_ = out.target;
  writing_ = incomplete_path(out.target);
  claim_incomplete();
  // This run's rows go to a file of its own until the first row, so that a run that fails
  // before it leaves the rows of an earlier failed run in the incomplete file. It is new and
  // named by no one else: its lock, taken for when it becomes the incomplete file, never waits.
  Temporary t;
  try {
    t = create_temporary_beside(writing_);
    temporary_ = t.path;
    ::flock(t.fd, LOCK_EX | LOCK_NB);
    file_ = ::fdopen(t.fd, "w+b");
    if (!file_) fail("cannot create", errno);
  } catch (...) {
    if (t.fd >= 0 && !file_) ::close(t.fd);
    remove_temporary(temporary_);
    temporary_.clear();
    release_incomplete();
    throw;
  }
}

void ResultWriter::claim_incomplete() {
  // open the incomplete file (made if absent) and lock it; if it was renamed or removed between
  // the open and the lock (the other run committed), the name now means another file: again
  for (int attempt = 0; attempt < 100; ++attempt) {
    // read-only is enough for a lock; O_NOFOLLOW and O_NONBLOCK: a link or a FIFO planted under
    // this name is refused, never opened through
    const int flags = O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC;
    int fd = ::open(writing_.c_str(), flags | O_CREAT | O_EXCL, 0666);
    bool created = fd >= 0;
    if (!created && errno == EEXIST) fd = ::open(writing_.c_str(), flags);
    if (fd < 0) {
      if (errno == ENOENT) continue;
      if (errno == ELOOP)
        throw WriteError(printable(writing_) + ": is a link; the incomplete file of " +
                         printable(path_) + " must be a file of its own: remove the link");
      fail("cannot create", errno);
    }
    struct stat kind {};
    if (::fstat(fd, &kind) != 0 || !S_ISREG(kind.st_mode)) {
      ::close(fd);
      throw WriteError(printable(writing_) + ": is not a regular file; the incomplete file of " +
                       printable(path_) + " must be one: remove it");
    }
    if (!try_lock(fd)) {
      ::close(fd);
      busy(path_, writing_);
    }
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) == 0 && ::stat(writing_.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
      lock_fd_ = fd;
      created_incomplete_ = created;
      return;
    }
    ::close(fd);
  }
  busy(path_, writing_);
}

void ResultWriter::release_incomplete() {
  if (lock_fd_ < 0) return;
  // an empty incomplete file made only to hold the lock goes; an earlier run's rows stay
  struct stat st {};
  if (created_incomplete_ && ::fstat(lock_fd_, &st) == 0 && st.st_size == 0)
    ::unlink(writing_.c_str());
  ::close(lock_fd_);
  lock_fd_ = -1;
}

void ResultWriter::publish_rows() {
  // the first row: this run's file becomes the incomplete file, replacing an earlier run's
  if (temporary_.empty()) return;
  if (std::rename(temporary_.c_str(), writing_.c_str()) != 0)
    fail("cannot rename its rows into place", errno);
  remove_temporary(temporary_);  // its folder
  temporary_.clear();
  ::close(lock_fd_);  // the old incomplete file; this one is locked through file_
  lock_fd_ = -1;
}

void ResultWriter::close_file() {
  std::FILE* f = file_;
  file_ = nullptr;
  const int status = borrowed_ ? std::fflush(f) : std::fclose(f);
  if (status != 0) fail("cannot close", errno);
}

ResultWriter::~ResultWriter() {
  if (file_) {
    try {
      close_file();  // a failure here has nowhere to go: the run has already failed
    } catch (const WriteError&) {
    }
  }
  remove_temporary(temporary_);
  release_incomplete();
}

void ResultWriter::abandon() {
  try {
    if (file_) close_file();
  } catch (const WriteError&) {
  }
  remove_temporary(temporary_);
  temporary_.clear();
  release_incomplete();
  throw;
}

void ResultWriter::fail(const char* what, int err) const {
  throw WriteError(printable(writing_) + ": " + what + ": " + std::strerror(err));
}

void ResultWriter::write(const void* data, std::size_t n) {
  if (!file_) throw WriteError(printable(path_) + ": written to after commit()");
  if (std::fwrite(data, 1, n, file_) != n) fail("cannot write", errno);
}

void ResultWriter::row_written() {
  ++rows_;
  if (rows_ == 1) publish_rows();
  if (std::chrono::steady_clock::now() - last_flush_ >= std::chrono::seconds(1)) flush();
}

void ResultWriter::flush() {
  if (!file_) throw WriteError(printable(path_) + ": flushed after commit()");
  finish_header();
  if (std::fflush(file_) != 0) fail("cannot write", errno);
  last_flush_ = std::chrono::steady_clock::now();
}

void ResultWriter::commit() {
  flush();
  if (target_.empty()) {  // written in place
    close_file();
    committed_ = true;
    return;
  }
  // renamed while this run still holds its lock, so no other run can take the incomplete name
  // between the rename and the lock's release
  const std::string from = temporary_.empty() ? writing_ : temporary_;
  struct stat old {};
  if (::stat(target_.c_str(), &old) == 0 && S_ISREG(old.st_mode))
    ::fchmod(::fileno(file_), old.st_mode & 0777);  // a replaced file keeps its permissions
  try {
    rename_durably(::fileno(file_), from, target_, path_);
  } catch (const WriteError& e) {
    // the rows stay where they are, under a name that is not removed: the message says where
    if (!temporary_.empty() && std::rename(temporary_.c_str(), writing_.c_str()) == 0) {
      remove_temporary(temporary_);
      temporary_.clear();
    }
    std::fclose(file_);
    file_ = nullptr;
    throw WriteError(std::string(e.what()) + "; the complete result is in " +
                     printable(temporary_.empty() ? writing_ : temporary_));
  }
  remove_temporary(temporary_);  // its folder, when the run ended before its first row
  temporary_.clear();
  committed_ = true;
  close_file();
  release_incomplete();  // only when the run ended before its first row: nothing else holds it
}

// ---- CSV

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& names,
                     std::vector<int> columns, std::size_t row_size)
    : ResultWriter(path, std::move(columns), false, row_size) {
  if (names.size() != columns_.size())
    throw ParameterError(printable(path) + ": " + std::to_string(names.size()) + " names for " +
                         std::to_string(columns_.size()) + " columns");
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
    write(header.data(), header.size());
    flush();
  } catch (const WriteError&) {
    abandon();
  }
}

void CsvWriter::put(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  line_.append(buf, ec == std::errc() ? end : buf);
}

void CsvWriter::write_row(double t, const double* y) {
  line_.clear();
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, t, std::chars_format::general, 15);
  line_.append(buf, ec == std::errc() ? end : buf);
  for (int c : columns_) {
    line_.push_back(',');
    put(y[c]);
  }
  line_.push_back('\n');
  write(line_.data(), line_.size());
  row_written();
}

// ---- MAT v4
//
// Each matrix: a header of five int32 (type, rows, columns, imaginary flag, name length with its
// NUL), the name, then the values column by column. type = 1000·M + 100·O + 10·P + T with M = 0
// (IEEE little-endian), O = 0, P the element type (0 double, 2 int32, 5 uint8) and T = 0 numeric
// or 1 text.

namespace {

static_assert(sizeof(double) == 8 && sizeof(std::int32_t) == 4, "MAT v4 needs IEEE doubles");

constexpr std::int32_t kDouble = 0, kInt32 = 20, kText = 51;

/// The five-int32 header of a matrix, then its name.
std::string mat_header(std::int32_t type, std::int32_t rows, std::int32_t cols, const char* name) {
  const std::int32_t h[5] = {type, rows, cols, 0, static_cast<std::int32_t>(std::strlen(name) + 1)};
  std::string out(reinterpret_cast<const char*>(h), sizeof h);
  out.append(name, std::strlen(name) + 1);
  return out;
}

/// A text matrix with one string per column (binTrans), padded with blanks.
std::string mat_text_columns(const char* name, const std::vector<std::string>& strings) {
  std::size_t rows = 1;  // a zero-row matrix is legal but some readers dislike it
  for (const std::string& s : strings) rows = std::max(rows, s.size());
  std::string out = mat_header(kText, static_cast<std::int32_t>(rows),
                               static_cast<std::int32_t>(strings.size()), name);
  for (const std::string& s : strings) out += s + std::string(rows - s.size(), ' ');
  return out;
}

}  // namespace

MatWriter::MatWriter(const std::string& path, const std::vector<std::string>& names,
                     std::vector<int> columns, const std::vector<std::string>& descriptions,
                     std::size_t row_size)
    : ResultWriter(path, std::move(columns), /*regular_only=*/true, row_size) {
  try {
    if (names.size() != columns_.size() ||
        (!descriptions.empty() && descriptions.size() != names.size()))
      throw WriteError(path + ": " + std::to_string(names.size()) + " names for " +
                       std::to_string(columns_.size()) + " columns and " +
                       std::to_string(descriptions.size()) + " descriptions");
    const int n = static_cast<int>(names.size()) + 1;  // with time
    std::vector<std::string> all_names{"time"}, all_descriptions{"Time in [s]"};
    all_names.insert(all_names.end(), names.begin(), names.end());
    all_descriptions.resize(n);
    for (std::size_t k = 0; k < descriptions.size(); ++k) all_descriptions[k + 1] = descriptions[k];

    // Aclass: four strings as the rows of a 4 × 11 text matrix (stored column by column)
    const char* aclass[4] = {"Atrajectory", "1.1", "", "binTrans"};
    std::string out = mat_header(kText, 4, 11, "Aclass");
    for (int c = 0; c < 11; ++c)
      for (const char* s : aclass) out += c < static_cast<int>(std::strlen(s)) ? s[c] : ' ';
    out += mat_text_columns("name", all_names);
    out += mat_text_columns("description", all_descriptions);
    out += mat_header(kInt32, 4, n, "dataInfo");
    for (int k = 0; k < n; ++k) {
      // (matrix, column, linear interpolation, undefined outside the time range); time: 0
      const std::int32_t info[4] = {k == 0 ? 0 : 2, k + 1, 0, -1};
      out.append(reinterpret_cast<const char*>(info), sizeof info);
    }
    out += mat_header(kDouble, 1, 2, "data_1");
    data_1_at_ = static_cast<long>(out.size());
    out.append(2 * sizeof(double), '\0');
    data_2_at_ = static_cast<long>(out.size());
    out += mat_header(kDouble, n, 0, "data_2");
    write(out.data(), out.size());
    data_end_ = static_cast<long>(out.size());
    flush();
  } catch (const WriteError&) {
    abandon();
  }
}

MatWriter::~MatWriter() {
  // a run that failed: the rows so far stay a readable file (the base class closes it)
  if (!file_ || rows() == 0) return;
  try {
    finish_header();
  } catch (const WriteError&) {
  }
}

void MatWriter::write_row(double t, const double* y) {
  if (rows() == 0) t_first_ = t;
  t_pending_ = t;
  pending_.push_back(t);
  for (int c : columns_) pending_.push_back(y[c]);
  row_written();
}

void MatWriter::finish_header() {
  // The columns written since the last flush go to the disk first, then the header's counts
  // (data_1's time range, data_2's number of columns) are rewritten to say exactly that much.
  // A write that fails part-way is cut back to the last complete column, so the file always
  // holds what its header says.
  const std::size_t per_row = columns_.size() + 1;
  if (!pending_.empty()) {
    try {
      if (std::fseek(file_, data_end_, SEEK_SET) != 0) fail("cannot seek", errno);
      write(pending_.data(), pending_.size() * sizeof(double));
      if (std::fflush(file_) != 0) fail("cannot write", errno);
    } catch (const WriteError&) {
      std::clearerr(file_);
      if (::ftruncate(::fileno(file_), data_end_) != 0) {
      }  // nothing more to do: the header below still says what was complete
      pending_.clear();
      write_counts();
      throw;
    }
    data_end_ += static_cast<long>(pending_.size() * sizeof(double));
    on_disk_ += static_cast<std::int32_t>(pending_.size() / per_row);
    t_last_ = t_pending_;
    pending_.clear();
  }
  write_counts();
}

void MatWriter::write_counts() {
  const double range[2] = {t_first_, on_disk_ > 0 ? t_last_ : t_first_};
  if (std::fseek(file_, data_1_at_, SEEK_SET) != 0) fail("cannot seek", errno);
  write(range, sizeof range);
  if (std::fseek(file_, data_2_at_ + 2 * sizeof(std::int32_t), SEEK_SET) != 0)
    fail("cannot seek", errno);
  write(&on_disk_, sizeof on_disk_);
}

std::unique_ptr<ResultWriter> open_results(const std::string& path,
                                           const std::vector<std::string>& names,
                                           std::vector<int> columns, std::size_t row_size) {
  if (ends_with_mat(path))
    return std::make_unique<MatWriter>(path, names, std::move(columns), std::vector<std::string>{},
                                       row_size);
  return std::make_unique<CsvWriter>(path, names, std::move(columns), row_size);
}

std::unique_ptr<ResultWriter> open_results(const Dae& dae, const std::string& path,
                                           OutputSelection selection) {
  const std::size_t row_size = static_cast<std::size_t>(dae.full_size()) +
                               (selection.derived ? dae.derived_names().size() : 0);
  auto writer = open_results(path, selection.names, std::move(selection.variables), row_size);
  if (selection.derived) {
    // a row's derived outputs after its unknowns, in buffers the writer owns
    struct Rows {
      Dae::Workspace ws;
      std::vector<double> y;
    };
    auto rows = std::make_shared<Rows>(Rows{dae.make_workspace(), {}});
    rows->y.resize(static_cast<std::size_t>(dae.full_size()) + dae.derived_names().size());
    writer->extend_rows([&dae, rows](const double* y) {
      std::copy(y, y + dae.full_size(), rows->y.begin());
      dae.derived_outputs(y, rows->y.data() + dae.full_size(), rows->ws);
      return static_cast<const double*>(rows->y.data());
    });
  }
  return writer;
}

std::unique_ptr<ResultWriter> write_results(const Dae& dae, const std::string& path,
                                            const std::vector<std::string>& patterns) {
  return open_results(dae, path, select_outputs(dae, patterns));
}

}  // namespace flexframe
