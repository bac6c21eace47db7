// The result writers on their own: CSV quoting read back, and MAT v4 files that stay valid
// whatever happens to the run: the byte layout checked by hand (an independent reader,
// scipy.io.loadmat, checks the rest in tests/app/mat_results.py), a writer destroyed mid-run,
// a target that cannot hold a MAT file, misuse after commit().
#include "flexframe/core/results.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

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

}  // namespace
}  // namespace flexframe
