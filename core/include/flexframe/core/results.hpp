// flexframe/core/results.hpp — writing a run's results: CSV, or MAT v4 in the layout of Dymola and
// OpenModelica result files (`dsres.mat`), chosen by the file's extension.
//
//   auto out = write_results(dae, "swing.mat", {"elbow.phi", "lower.frame_b.r_0[*]"});
//   simulate(dae, options, out->output());
//   out->commit();  // swing.incomplete.mat becomes swing.mat
//
// Nothing a run writes can destroy an earlier complete result. The path is resolved as every
// writer resolves it (output_file.hpp: links followed, devices and pipes written in place, never
// appended to). A regular target is written in three steps:
//   - set-up: the header goes to a hidden file of this run's own beside the target, and the
//     incomplete name `results.incomplete.csv` is locked (flock): a second run to the same target
//     is refused while this one lives, instead of mixing its rows into this one's;
//   - the first row: this run's file is renamed to `results.incomplete.csv`, replacing the rows an
//     earlier failed run left there; complete rows reach the disk at least once a second of wall
//     time, and the incomplete file is a valid file of its format at every such moment;
//   - commit(): the incomplete file is renamed onto the target.
// A writer destroyed without commit() (the run failed or was interrupted) keeps the incomplete
// file when it has at least one row; a run that fails before its first row leaves every file as
// it was, an earlier run's incomplete file included.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace flexframe {

class Dae;

/// Splits one CSV line into fields, honouring RFC 4180 double quotes.
std::vector<std::string> split_csv_line(const std::string& line);

/// `dir/name.csv` -> `dir/name.incomplete.csv` (the suffix goes before the last extension).
std::string incomplete_path(const std::string& path);

/// Glob match with '*' (any run of characters) and '?' (one character).
bool glob_match(const std::string& pattern, const std::string& text);

/// The outputs a selection keeps: their names and their indices into the full y, extended by
/// the derived outputs (an index v >= Dae::full_size() is derived output v − full_size()).
struct OutputSelection {
  std::vector<std::string> names;
  std::vector<int> variables;
  bool derived = false;  ///< some are derived outputs: open_results(dae, …) computes them
};

/// The outputs of `dae` (Dae::output_names, then Dae::derived_names) matching one of `patterns`
/// ('*' and '?' globs), in the Dae's order; all of them when `patterns` is empty.
/// @throws ParameterError for a pattern that matches nothing, naming it as `what` '<pattern>'
/// and showing names this model has.
OutputSelection select_outputs(const Dae& dae, const std::vector<std::string>& patterns,
                               const std::string& what = "output pattern");

/// A result file being written: the life cycle described at the top of this file. The format
/// (CsvWriter, MatWriter) decides what a row looks like on disk.
class ResultWriter {
 public:
  virtual ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  /// Appends the values at time t: y[columns[k]] for each selected column (of y extended by
  /// extend_rows(), when set).
  /// @throws WriteError when the system refuses the data (disk full, I/O error).
  void row(double t, const double* y) { write_row(t, extend_ ? extend_(y) : y); }
  /// Each row's y passes through `extend` first (the derived outputs appended: open_results
  /// with a Dae).
  void extend_rows(std::function<const double*(const double*)> extend) {
    extend_ = std::move(extend);
  }
  /// Hands every complete row to the system; the file is valid as it stands. @throws WriteError.
  void flush();
  /// Closes the file and renames it to the target. @throws WriteError.
  void commit();
  /// row() as simulate()'s output function (the writer must outlive the run).
  std::function<void(double, const double*, const double*)> output() {
    return [this](double t, const double* y, const double*) { row(t, y); };
  }

  int rows() const { return rows_; }
  const std::string& path() const { return path_; }
  /// Where the rows are while the run goes on (path() itself for a device, a pipe or a stream).
  const std::string& writing_path() const { return writing_; }

 protected:
  /// The format's row(): y already extended.
  virtual void write_row(double t, const double* y) = 0;
  /// Resolves `path` (resolve_output), locks its incomplete name and opens this run's file;
  /// `regular_only` refuses a target that would be written in place (a pipe, a device, a
  /// stream). `row_size`, when not 0, is the length of the y passed to row(): every column must
  /// index into it. @throws WriteError; ParameterError for a column outside y.
  ResultWriter(const std::string& path, std::vector<int> columns, bool regular_only = false,
               std::size_t row_size = 0);
  /// Writes n bytes at the current position. @throws WriteError.
  void write(const void* data, std::size_t n);
  /// Called after each row: flushes once a second of wall time.
  void row_written();
  /// What the format must bring up to date before the file is valid (a MAT header's counts).
  virtual void finish_header() {}
  /// Closes and removes the incomplete file after a failure in a constructor, then rethrows.
  [[noreturn]] void abandon();
  [[noreturn]] void fail(const char* what, int err) const;
  /// fclose, or fflush for the program's own stdout and stderr. @throws WriteError.
  void close_file();

  std::FILE* file_ = nullptr;
  std::vector<int> columns_;
  std::function<const double*(const double*)> extend_;

 private:
  /// Locks the incomplete name (lock_fd_), made empty when absent. @throws WriteError when
  /// another run holds it.
  void claim_incomplete();
  /// Unlocks it, removing the empty file claim_incomplete() made.
  void release_incomplete();
  /// At the first row: this run's file becomes the incomplete file.
  void publish_rows();

  std::string path_;       // as given
  std::string target_;     // links followed; empty when written in place
  std::string writing_;    // the incomplete name (path_ when written in place)
  std::string temporary_;  // this run's file until the first row
  int lock_fd_ = -1;       // the incomplete file held locked until the first row
  bool created_incomplete_ = false;
  int rows_ = 0;
  bool committed_ = false;
  bool borrowed_ = false;  // file_ is stdout or stderr
  std::chrono::steady_clock::time_point last_flush_;
};

/// CSV: header `time,<names>` (names with a comma or quote quoted, RFC 4180), one row per output
/// time: t with 15 significant digits (the output grid's own decimal times, e.g. 0.477, not
/// 0.47700000000000004), then each value in the shortest exact decimal form.
class CsvWriter : public ResultWriter {
 public:
  /// Opens the file (the life cycle above) and writes the header. `columns` index into the y
  /// passed to row(); `row_size`, when not 0, is that y's length, checked against them.
  /// @throws WriteError naming the path and the system's reason if it cannot be created;
  /// ParameterError for names and columns that do not match.
  CsvWriter(const std::string& path, const std::vector<std::string>& names,
            std::vector<int> columns, std::size_t row_size = 0);

 private:
  void write_row(double t, const double* y) override;
  void put(double v);
  std::string line_;
};

/// MAT v4 in the layout Dymola and OpenModelica write (`Aclass` = Atrajectory, 1.1, binTrans):
///   Aclass       char 4 × 11     "Atrajectory", "1.1", "", "binTrans"
///   name         char, one column per variable, `time` first, padded with blanks
///   description  char, likewise ("Time in [s]" for time, empty for the others)
///   dataInfo     int32 4 × n: (2, column, 0, -1) per variable, (0, 1, 0, -1) for time
///   data_1       double 1 × 2: the first and last time (no parameters are stored)
///   data_2       double (n) × rows: one column per output time, time in row 1
/// little-endian. data_2 streams: the columns of each second go to the disk at a flush, followed
/// by the header's column count and data_1's last time, so the incomplete file is readable
/// after any flush (a write that fails part-way is cut back to the last whole column; a process
/// killed outright may lose up to a second of rows). The target must be seekable: a pipe is
/// refused.
/// Written by this small writer rather than libmatio: matio writes MAT v4 only from a whole
/// matrix in memory (its appending write, Mat_VarWriteAppend, is for HDF5-based MAT 7.3), and
/// streaming is what keeps every row of a run that fails.
class MatWriter : public ResultWriter {
 public:
  /// As CsvWriter's; `descriptions` is empty or one per name. @throws WriteError.
  MatWriter(const std::string& path, const std::vector<std::string>& names,
            std::vector<int> columns, const std::vector<std::string>& descriptions = {},
            std::size_t row_size = 0);
  ~MatWriter() override;

 private:
  void write_row(double t, const double* y) override;
  void finish_header() override;
  void write_counts();
  long data_1_at_ = 0, data_2_at_ = 0;  // file offsets of data_1's values and data_2's header
  long data_end_ = 0;                   // end of the last complete column on disk
  std::int32_t on_disk_ = 0;            // columns there
  double t_first_ = 0.0, t_last_ = 0.0, t_pending_ = 0.0;
  std::vector<double> pending_;  // columns since the last flush, written by finish_header()
};

/// The writer for `path`'s format: `.mat` (any case) gives MatWriter, anything else CsvWriter.
/// `row_size` as CsvWriter's.
std::unique_ptr<ResultWriter> open_results(const std::string& path,
                                           const std::vector<std::string>& names,
                                           std::vector<int> columns, std::size_t row_size = 0);

/// The writer for a selection of `dae`'s outputs (select_outputs): computes the derived outputs
/// of each row when the selection has some. The Dae must outlive the writer.
std::unique_ptr<ResultWriter> open_results(const Dae& dae, const std::string& path,
                                           OutputSelection selection);

/// The outputs of `dae` selected by `patterns` (select_outputs: the same selection as the
/// command line's --vars), written to `path` as CSV or MAT by its extension.
/// @throws ParameterError for a pattern that matches nothing; WriteError if the file cannot be
/// created.
std::unique_ptr<ResultWriter> write_results(const Dae& dae, const std::string& path,
                                            const std::vector<std::string>& patterns = {});

/// A result file read back (read_results): `time` and every variable as whole columns.
struct ResultTable {
  std::string path;
  std::vector<std::string> names;            ///< names[0] is "time"
  std::vector<std::vector<double>> columns;  ///< one per name, each rows() long
  /// What the reader left out and why (a last row cut short by a killed run), one line each,
  /// for the caller to show.
  std::vector<std::string> warnings;
  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
  /// Index of a variable by name, or -1: a hash look-up after index_names() (read_results calls
  /// it; call it again after changing names), else a scan.
  int find(const std::string& name) const;
  /// Builds find()'s index of names.
  void index_names();
  /// The names (without time) matching one of `patterns` ('*' and '?' globs), in the file's
  /// order; every pattern must match. @throws ParameterError naming the pattern, the file and
  /// names it does have.
  std::vector<int> select(const std::vector<std::string>& patterns) const;

 private:
  std::unordered_map<std::string, int> index_;
};

/// Reads a result file of either format (by extension: `.mat` MAT v4, otherwise CSV), as
/// written by CsvWriter and MatWriter, including an incomplete one; also MAT v4 files of Dymola
/// and OpenModelica (binTrans or binNormal, double or single precision, parameters in data_1).
/// @throws ParameterError naming the file and what is wrong with it.
ResultTable read_results(const std::string& path);

}  // namespace flexframe
