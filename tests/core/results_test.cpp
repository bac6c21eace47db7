// The result writers on their own: CSV quoting read back, and MAT v4 files that stay valid
// whatever happens to the run: the byte layout checked by hand (an independent reader,
// scipy.io.loadmat, checks the rest in tests/app/mat_results.py), a writer destroyed mid-run,
// a target that cannot hold a MAT file, misuse after commit().
#include "flexframe/core/results.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include "flexframe/core/errors.hpp"

namespace flexframe {
namespace {

std::string temp(const std::string& name) {
  return ::testing::TempDir() + "results_test_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The matrices of a MAT v4 file, read from its bytes: name -> (type, rows, cols, data offset).
struct Matrix {
  std::int32_t type, rows, cols;
  std::size_t data;
};
std::vector<std::pair<std::string, Matrix>> mat_layout(const std::string& bytes) {
  std::vector<std::pair<std::string, Matrix>> out;
  std::size_t at = 0;
  while (at < bytes.size()) {
    std::int32_t h[5];
    if (at + sizeof h > bytes.size()) throw std::runtime_error("truncated header");
    std::memcpy(h, bytes.data() + at, sizeof h);
    at += sizeof h;
    const std::string name(bytes.data() + at, static_cast<std::size_t>(h[4]) - 1);
    at += static_cast<std::size_t>(h[4]);
    const std::size_t element = h[0] == 0 ? 8 : h[0] == 20 ? 4 : 1;  // double, int32, uint8
    out.push_back({name, {h[0], h[1], h[2], at}});
    at += element * static_cast<std::size_t>(h[1]) * static_cast<std::size_t>(h[2]);
    if (at > bytes.size()) throw std::runtime_error(name + " is longer than the file");
  }
  return out;
}

double double_at(const std::string& bytes, std::size_t at) {
  double v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

TEST(Results, CsvQuotesNamesWithCommasAndQuotesAndReadsThemBack) {
  EXPECT_EQ(split_csv_line(R"(time,"R.T[1,2]","a ""b"" c",x)"),
            (std::vector<std::string>{"time", "R.T[1,2]", "a \"b\" c", "x"}));
}

TEST(Results, MatLayoutIsDymolasAndItsCountsFollowTheRows) {
  const std::string path = temp("layout.mat");
  const double y[3] = {10.0, 20.0, 30.0};
  {
    MatWriter w(path, {"b.x", "a.long_name"}, {2, 0});
    for (int k = 0; k < 4; ++k) w.row(0.25 * k, y);
    w.commit();
  }
  const std::string bytes = slurp(path);
  const auto m = mat_layout(bytes);  // also: the matrices fill the file exactly
  ASSERT_EQ(m.size(), 6u);
  const char* names[] = {"Aclass", "name", "description", "dataInfo", "data_1", "data_2"};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(m[k].first, names[k]);
  EXPECT_EQ(m[0].second.type, 51);  // text, uint8
  EXPECT_EQ(m[0].second.rows, 4);
  EXPECT_EQ(m[0].second.cols, 11);
  EXPECT_EQ(m[1].second.rows, 11);  // the longest name, "a.long_name"
  EXPECT_EQ(m[1].second.cols, 3);   // time and two variables, one per column (binTrans)
  EXPECT_EQ(bytes.substr(m[1].second.data, 11), "time       ");
  EXPECT_EQ(m[3].second.type, 20);  // int32
  const Matrix& d2 = m[5].second;
  EXPECT_EQ(d2.rows, 3);
  EXPECT_EQ(d2.cols, 4);
  // column k: time, then y[2], y[0] as the selection asks
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(double_at(bytes, d2.data + 24 * k), 0.25 * k);
    EXPECT_EQ(double_at(bytes, d2.data + 24 * k + 8), 30.0);
    EXPECT_EQ(double_at(bytes, d2.data + 24 * k + 16), 10.0);
  }
  EXPECT_EQ(double_at(bytes, m[4].second.data), 0.0);  // data_1: the time range
  EXPECT_EQ(double_at(bytes, m[4].second.data + 8), 0.75);
}

TEST(Results, AMatWriterDestroyedMidRunLeavesAValidFileWithEveryRow) {
  const std::string path = temp("failed.mat");
  const double y[1] = {1.5};
  {
    MatWriter w(path, {"x"}, {0});
    for (int k = 0; k < 7; ++k) w.row(k, y);
  }  // no commit: the run failed
  EXPECT_FALSE(std::ifstream(path).good());
  const std::string bytes = slurp(incomplete_path(path));
  const auto m = mat_layout(bytes);
  ASSERT_EQ(m.size(), 6u);
  EXPECT_EQ(m[5].second.cols, 7);
  EXPECT_EQ(double_at(bytes, m[4].second.data + 8), 6.0);
}

TEST(Results, AMatFileIsRefusedOnAPipeBeforeItIsOpened) {
  const std::string fifo = temp("pipe.mat");
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // opening a FIFO for writing would block until a reader came: the refusal must come first
  try {
    MatWriter w(fifo, {"x"}, {0});
    FAIL() << "accepted";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("regular file"), std::string::npos) << e.what();
  }
  std::remove(fifo.c_str());
}

TEST(Results, WritingAfterCommitIsAnErrorNotACrash) {
  const std::string path = temp("twice.csv");
  CsvWriter w(path, {"x"}, {0});
  const double y[1] = {1.0};
  w.row(0.0, y);
  w.commit();
  EXPECT_THROW(w.row(1.0, y), WriteError);
  EXPECT_THROW(w.commit(), WriteError);
}

TEST(Results, OpenResultsChoosesTheFormatByTheExtension) {
  const double y[1] = {2.0};
  for (const char* name : {"by_ext.MAT", "by_ext.csv"}) {
    const std::string path = temp(name);
    auto w = open_results(path, {"x"}, {0});
    w->row(0.0, y);
    w->commit();
    const std::string bytes = slurp(path);
    EXPECT_EQ(bytes.rfind("time,x\n", 0) == 0, std::string(name).find(".csv") != std::string::npos)
        << name;
  }
}

TEST(ResultReader, GivesBackExactlyWhatEitherWriterWrote) {
  // values the CSV must keep exactly (shortest exact decimal) and the MAT file bit for bit
  const std::vector<double> values = {0.1, -1.0 / 3.0, 6.02214076e23, 5e-324, -0.0, 1e300};
  for (const char* name : {"round_trip.csv", "round_trip.mat"}) {
    const std::string path = temp(name);
    {
      auto w = open_results(path, {"a", "R.T[1,2]"}, {0, 1});
      for (std::size_t i = 0; i + 1 < values.size(); i += 2) w->row(0.25 * i, &values[i]);
      w->commit();
    }
    const ResultTable t = read_results(path);
    ASSERT_EQ(t.names, (std::vector<std::string>{"time", "a", "R.T[1,2]"})) << name;
    ASSERT_EQ(t.rows(), 3u) << name;
    for (std::size_t r = 0; r < 3; ++r) {
      EXPECT_EQ(t.columns[0][r], 0.5 * static_cast<double>(r)) << name;
      EXPECT_EQ(t.columns[1][r], values[2 * r]) << name << " row " << r;
      EXPECT_EQ(t.columns[2][r], values[2 * r + 1]) << name << " row " << r;
      EXPECT_EQ(std::signbit(t.columns[1][r]), std::signbit(values[2 * r])) << name;
    }
    EXPECT_EQ(t.select({"R.*"}), (std::vector<int>{2}));
    EXPECT_THROW((void)t.select({"b*"}), ParameterError);
  }
}

/// A MAT v4 matrix: header, name, values (as `bytes` of the element type).
std::string mat_matrix(std::int32_t type, std::int32_t rows, std::int32_t cols, const char* name,
                       const std::string& bytes) {
  const std::int32_t h[5] = {type, rows, cols, 0, static_cast<std::int32_t>(std::strlen(name) + 1)};
  return std::string(reinterpret_cast<const char*>(h), sizeof h) +
         std::string(name, std::strlen(name) + 1) + bytes;
}

template <class T>
std::string raw(std::initializer_list<T> v) {
  std::string out;
  for (T x : v) out.append(reinterpret_cast<const char*>(&x), sizeof x);
  return out;
}

TEST(ResultReader, ReadsDymolasUntransposedLayoutWithParametersAndNegatedAliases) {
  // binNormal: one string per row; dataInfo n × 4; data_2 rows × variables, single precision.
  // Variables: time; m, a parameter (data_1 column 2); x (data_2 column 2); y = −x.
  std::string aclass(4 * 11, ' ');
  const char* rows[4] = {"Atrajectory", "1.1", "", "binNormal"};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < static_cast<int>(std::strlen(rows[r])); ++c) aclass[c * 4 + r] = rows[r][c];
  std::string names(4 * 4, ' ');  // 4 names of 4 characters, stored column by column
  const char* n[4] = {"time", "m", "x", "y"};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < static_cast<int>(std::strlen(n[r])); ++c) names[c * 4 + r] = n[r][c];
  // dataInfo column-major, n × 4: the matrices, then the signed columns, then two more fields
  const std::string info = raw<std::int32_t>({0, 1, 2, 2, 1, 2, 2, -2, 0, 0, 0, 0, -1, 0, 0, 0});
  const std::string data1 = raw<double>({0.0, 1.0, 2.0, 2.0});  // 2 × 2: rows (t, m) at both ends
  const std::string data2 = raw<float>({0.0f, 0.5f, 1.0f, 10.0f, 20.0f, 30.0f});  // 3 × 2
  const std::string bytes =
      mat_matrix(51, 4, 11, "Aclass", aclass) + mat_matrix(51, 4, 4, "name", names) +
      mat_matrix(20, 4, 4, "dataInfo", info) + mat_matrix(0, 2, 2, "data_1", data1) +
      mat_matrix(10, 3, 2, "data_2", data2);
  const std::string path = temp("dymola_normal.mat");
  std::ofstream(path, std::ios::binary) << bytes;
  const ResultTable t = read_results(path);
  ASSERT_EQ(t.names, (std::vector<std::string>{"time", "m", "x", "y"}));
  EXPECT_EQ(t.columns[0], (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(t.columns[1], (std::vector<double>{2.0, 2.0, 2.0}));
  EXPECT_EQ(t.columns[2], (std::vector<double>{10.0, 20.0, 30.0}));
  EXPECT_EQ(t.columns[3], (std::vector<double>{-10.0, -20.0, -30.0}));
  // cut short: an error naming the file, not a crash
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() - 5);
  EXPECT_THROW((void)read_results(path), ParameterError);
}

TEST(ResultReader, RefusesWhatIsNotAResultFileAndSaysWhere) {
  const std::string path = temp("not_results.csv");
  std::ofstream(path) << "time,x\n0,1\n0.5,abc\n";
  try {
    (void)read_results(path);
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3, column 2 (x): not a number: 'abc'"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(path) << "time,x\n0,1,2\n";
  EXPECT_THROW((void)read_results(path), ParameterError);
  std::ofstream(path) << "t,x\n0,1\n";
  EXPECT_THROW((void)read_results(path), ParameterError);
  EXPECT_THROW((void)read_results(temp("no_such_file.mat")), ParameterError);
}

}  // namespace
}  // namespace flexframe
