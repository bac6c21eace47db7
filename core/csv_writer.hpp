// core/csv_writer.hpp — writes a trajectory as CSV: header `time,<names>`, one row per output time.
//
// Nothing a run writes can destroy an earlier complete result. While the run goes on, rows go to
// a file beside the target whose name marks it incomplete: `results.csv` is written as
// `results.incomplete.csv`. commit() renames it into place when the run has ended. A writer
// destroyed without commit() (the run failed or was interrupted) keeps the incomplete file when
// it holds at least one row and removes it otherwise, so a run that fails during set-up leaves
// the target and every other file as they were. Complete rows reach the disk at least once a
// second of wall time. A target that exists and is not a regular file (/dev/stdout, a pipe) is
// written directly.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace flexframe {

/// Splits one CSV line into fields, honouring RFC 4180 double quotes.
std::vector<std::string> split_csv_line(const std::string& line);

/// `dir/name.csv` -> `dir/name.incomplete.csv` (the suffix goes before the last extension).
std::string incomplete_path(const std::string& path);

class CsvWriter {
 public:
  /// Opens the incomplete file beside `path` and writes the header. `columns` index into the y
  /// passed to row().
  /// @throws WriteError naming the path and the system's reason if it cannot be created.
  CsvWriter(const std::string& path, const std::vector<std::string>& names,
            std::vector<int> columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Appends one row: t with 15 significant digits (the output grid's own decimal times, e.g.
  /// 0.477, not 0.47700000000000004), then y[columns[k]] in the shortest exact decimal form.
  /// @throws WriteError when the system refuses the data (disk full, I/O error).
  void row(double t, const double* y);
  /// Hands every complete row to the system. @throws WriteError.
  void flush();
  /// Closes the file and renames it to the target. @throws WriteError.
  void commit();

  int rows() const { return rows_; }
  const std::string& path() const { return path_; }
  /// Where the rows are while the run goes on (path() itself for a non-regular target).
  const std::string& writing_path() const { return writing_; }

 private:
  [[noreturn]] void fail(const char* what, int err);
  void put(double v);
  std::string path_, writing_;
  std::FILE* file_ = nullptr;
  std::vector<int> columns_;
  std::string line_;
  int rows_ = 0;
  bool committed_ = false;
  std::chrono::steady_clock::time_point last_flush_;
};

}  // namespace flexframe
