// core/csv_writer.hpp — writes a trajectory as CSV: header `time,<names>`, one row per output time.
//
// Rows are flushed regularly and when the writer is destroyed, so a run that fails keeps every
// row written before the failure.
#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace flexframe {

/// Splits one CSV line into fields, honouring RFC 4180 double quotes.
std::vector<std::string> split_csv_line(const std::string& line);

class CsvWriter {
 public:
  /// Opens `path` and writes the header. `columns` index into the y passed to row().
  /// @throws std::runtime_error if the file cannot be opened.
  CsvWriter(const std::string& path, const std::vector<std::string>& names,
            std::vector<int> columns);
  ~CsvWriter();
  /// Appends one row: t, then y[columns[k]] for every column, shortest exact decimal form.
  void row(double t, const double* y);
  int rows() const { return rows_; }

 private:
  void put(double v);
  std::ofstream out_;
  std::vector<int> columns_;
  std::string line_;
  int rows_ = 0;
};

}  // namespace flexframe
