// What every writer does with the path it is given (core/output_file.hpp, docs/errors.md): links
// followed and kept, devices and pipes written in place and never replaced, disks, folders and
// sockets refused, nothing appended to; result files locked against a second writer and never
// losing the rows of an earlier failed run; readers that leave out a killed run's torn last row.
// Every special file is made here, in the test's own folder (mknod, mkfifo): never /dev.
#include "flexframe/core/output_file.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

/// A fresh, empty folder for the running test.
std::string folder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir =
      ::testing::TempDir() + "output_file_" + info->test_suite_name() + "_" + info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

bool is_char_device(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

/// A character device equal to /dev/null (1, 3) in `dir`; tests run as root (CI does).
std::string null_device(const std::string& dir) {
  const std::string p = dir + "/null";
  if (::mknod(p.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) return "";
  return p;
}

/// Files in `dir` (names only), to see that nothing is left behind.
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// A CSV result of `rows` rows through the result writer, committed or not.
void write_rows(const std::string& path, int rows, bool commit, double offset = 0.0) {
  CsvWriter w(path, {"x"}, {0});
  for (int i = 0; i < rows; ++i) {
    const double y = offset + i;
    w.row(0.1 * i, &y);
  }
  if (commit) w.commit();
}

// ---- resolve_output and OutputFile

TEST(OutputPath, ALinkIsFollowedAndTheFileItNamesReplacedWholeNotAppendedTo) {
  const std::string d = folder();
  put(d + "/t.csv", "time,x\n0,42\n");
  fs::create_symlink("t.csv", d + "/l.csv");
  write_rows(d + "/l.csv", 2, true);
  EXPECT_TRUE(fs::is_symlink(d + "/l.csv"));
  EXPECT_EQ(slurp(d + "/t.csv"), "time,x\n0,0\n0.1,1\n");  // one header, the new rows only
  EXPECT_EQ(listing(d), (std::vector<std::string>{"l.csv", "t.csv"}));
}

TEST(OutputPath, ADanglingLinkNamesTheFileToCreate) {
  const std::string d = folder();
  fs::create_directories(d + "/sub");
  fs::create_symlink("sub/new.html", d + "/page.html");
  write_output_file(d + "/page.html", "<p>x</p>");
  EXPECT_TRUE(fs::is_symlink(d + "/page.html"));
  EXPECT_EQ(slurp(d + "/sub/new.html"), "<p>x</p>");
}

TEST(OutputPath, LinksInTheFolderPartAreResolvedToo) {
  const std::string d = folder();
  fs::create_directories(d + "/real");
  fs::create_directory_symlink("real", d + "/alias");
  const OutputPath o = resolve_output(d + "/alias/r.csv");
  EXPECT_FALSE(o.in_place);
  EXPECT_EQ(o.target, fs::canonical(d + "/real").string() + "/r.csv");
}

TEST(OutputPath, AnExistingFileIsReplacedWholeAndKeepsItsPermissions) {
  const std::string d = folder();
  put(d + "/r.txt", "an old and longer content\n");
  fs::permissions(d + "/r.txt", fs::perms::owner_read | fs::perms::owner_write);
  write_output_file(d + "/r.txt", "new\n");
  EXPECT_EQ(slurp(d + "/r.txt"), "new\n");
  EXPECT_EQ(fs::status(d + "/r.txt").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(listing(d), (std::vector<std::string>{"r.txt"}));  // no temporary left
}

TEST(OutputPath, ACharacterDeviceIsWrittenInPlaceNeverReplacedByAFile) {
  const std::string d = folder();
  const std::string dev = null_device(d);
  ASSERT_FALSE(dev.empty()) << "mknod needs root";
  write_output_file(dev, "<html>page</html>");
  EXPECT_TRUE(is_char_device(dev));
  write_rows(dev, 3, true);  // the result writer as well
  EXPECT_TRUE(is_char_device(dev));
  fs::create_symlink("null", d + "/link");  // and through a link to it
  write_output_file(d + "/link", "x");
  EXPECT_TRUE(is_char_device(dev));
  EXPECT_TRUE(fs::is_symlink(d + "/link"));
  EXPECT_EQ(listing(d), (std::vector<std::string>{"link", "null"}));
}

TEST(OutputPath, AFifoGetsTheBytesInPlace) {
  const std::string d = folder();
  const std::string fifo = d + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // the reader is there first (opened without waiting for a writer); the bytes fit the pipe
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  write_output_file(fifo, "through the pipe\n");
  char buf[64] = {};
  const ssize_t n = ::read(reader, buf, sizeof buf - 1);
  ::close(reader);
  EXPECT_EQ(std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0), "through the pipe\n");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(OutputPath, AFifoThatNoOneReadsIsRefusedAtOnceNotWaitedOn) {
  const std::string d = folder();
  const std::string fifo = d + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    write_output_file(fifo, "x");
    FAIL();
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no process reads"));
  }
  EXPECT_THROW(write_rows(fifo, 1, true), WriteError);
}

TEST(OutputPath, ABlockDeviceAFolderAndASocketAreRefusedAndLeftAlone) {
  const std::string d = folder();
  const std::string disk = d + "/disk";
  ASSERT_EQ(::mknod(disk.c_str(), S_IFBLK | 0600, makedev(7, 0)), 0) << "mknod needs root";
  EXPECT_THROW(
      try { write_output_file(disk, "x"); } catch (const WriteError& e) {
        EXPECT_THAT(e.what(), HasSubstr("block device"));
        throw;
      },
      WriteError);
  struct stat st {};
  ASSERT_EQ(::lstat(disk.c_str(), &st), 0);
  EXPECT_TRUE(S_ISBLK(st.st_mode));
  EXPECT_THROW(write_output_file(d, "x"), WriteError);
  EXPECT_THROW(write_output_file(d + "/", "x"), WriteError);
  EXPECT_THROW(write_output_file("", "x"), WriteError);
  EXPECT_THROW(write_output_file(d + "/no/such/folder/r.csv", "x"), WriteError);
  // a socket
  const std::string sock = d + "/sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  if (sock.size() < sizeof addr.sun_path &&
      ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    EXPECT_THROW(write_output_file(sock, "x"), WriteError);
    EXPECT_THROW(write_rows(sock, 1, true), WriteError);
  }
  ::close(fd);
}

TEST(OutputPath, ALoopOfLinksIsRefused) {
  const std::string d = folder();
  fs::create_symlink("b", d + "/a");
  fs::create_symlink("a", d + "/b");
  EXPECT_THROW(write_output_file(d + "/a", "x"), WriteError);
}

TEST(OutputPath, SameFileComparesFilesNotPathStrings) {
  const std::string d = folder();
  put(d + "/r.csv", "time\n");
  fs::create_symlink("r.csv", d + "/l.csv");
  EXPECT_TRUE(same_file(d + "/r.csv", d + "/./r.csv"));
  EXPECT_TRUE(same_file(d + "/r.csv", d + "/l.csv"));
  EXPECT_FALSE(same_file(d + "/r.csv", d + "/other.csv"));
}

TEST(OutputFile, DestroyedWithoutCommitLeavesTheTargetAsItWas) {
  const std::string d = folder();
  put(d + "/r.svg", "old");
  {
    OutputFile f(d + "/r.svg");
    f.write("half a drawi");
  }
  EXPECT_EQ(slurp(d + "/r.svg"), "old");
  EXPECT_EQ(listing(d), (std::vector<std::string>{"r.svg"}));
}

// ---- result files: the lock and the incomplete file

TEST(ResultFile, ASecondWriterIsRefusedWhileTheFirstLivesAndTheFirstStaysWhole) {
  const std::string d = folder();
  const std::string r = d + "/r.csv";
  auto first = std::make_unique<CsvWriter>(r, std::vector<std::string>{"x"}, std::vector<int>{0});
  const double y = 1.0;
  first->row(0.0, &y);
  try {
    CsvWriter second(r, {"x"}, {0});
    FAIL() << "a second writer of " << r << " was let in";
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr("another run is writing it"));
    EXPECT_THAT(e.what(), HasSubstr("r.incomplete.csv"));
  }
  first->row(0.1, &y);
  first->commit();
  first.reset();
  EXPECT_EQ(slurp(r), "time,x\n0,1\n0.1,1\n");
  write_rows(r, 1, true);  // once the first has ended, the path is free again
  EXPECT_EQ(slurp(r), "time,x\n0,0\n");
  EXPECT_EQ(listing(d), (std::vector<std::string>{"r.csv"}));
}

TEST(ResultFile, ARerunThatFailsBeforeItsFirstRowKeepsTheRowsAnEarlierFailedRunLeft) {
  const std::string d = folder();
  const std::string r = d + "/r.csv", partial = d + "/r.incomplete.csv";
  write_rows(r, 3, false);  // a failed run: its three rows kept
  const std::string kept = slurp(partial);
  ASSERT_EQ(kept, "time,x\n0,0\n0.1,1\n0.2,2\n");
  { CsvWriter rerun(r, {"x"}, {0}); }  // fails during set-up
  EXPECT_EQ(slurp(partial), kept);
  EXPECT_FALSE(fs::exists(r));
  write_rows(r, 1, false, 7.0);  // a rerun that fails after a row: its row replaces them
  EXPECT_EQ(slurp(partial), "time,x\n0,7\n");
  EXPECT_EQ(listing(d), (std::vector<std::string>{"r.incomplete.csv"}));
}

TEST(ResultFile, ARunThatFailsBeforeItsFirstRowLeavesNoFileBehind) {
  const std::string d = folder();
  { CsvWriter w(d + "/r.csv", {"x"}, {0}); }
  { MatWriter w(d + "/r.mat", {"x"}, {0}); }
  EXPECT_TRUE(listing(d).empty());
}

TEST(ResultFile, AColumnOutsideTheRowIsRefusedBeforeAnyRow) {
  const std::string d = folder();
  EXPECT_THROW(CsvWriter(d + "/r.csv", {"x"}, {5}, 3), ParameterError);
  EXPECT_THROW(CsvWriter(d + "/r.csv", {"x"}, {-1}), ParameterError);
  EXPECT_THROW(CsvWriter(d + "/r.csv", {"x", "y"}, {0}), ParameterError);
  EXPECT_THROW(MatWriter(d + "/r.mat", {"x"}, {3}, {}, 3), ParameterError);
  EXPECT_TRUE(listing(d).empty());
}

// ---- readers

TEST(ResultReader, LeavesOutATornLastRowWithAWarning) {
  const std::string d = folder();
  put(d + "/r.csv", "time,x,y\n0,1,2\n0.1,3,4\n0.2,5");  // killed mid-row: no line break
  const ResultTable t = read_results(d + "/r.csv");
  EXPECT_EQ(t.rows(), 2u);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_THAT(t.warnings[0], HasSubstr("line (4) is cut short"));
  put(d + "/s.csv", "time,x,y\n0,1,2\n0.1,3\n0.2,5,6\n");  // a short row inside is an error
  EXPECT_THROW(read_results(d + "/s.csv"), ParameterError);
  put(d + "/u.csv", "time,x\n0,1\n0.1,2");  // a complete last row without a line break counts
  EXPECT_EQ(read_results(d + "/u.csv").rows(), 2u);
}

TEST(ResultReader, LeavesOutTheBytesAKilledMatWriterLeftAfterData2) {
  const std::string d = folder();
  {
    MatWriter w(d + "/r.mat", {"x"}, {0});
    for (int i = 0; i < 3; ++i) {
      const double y = i;
      w.row(0.1 * i, &y);
    }
    w.commit();
  }
  const double torn = 0.3;  // half of a fourth column (time, x): one double of two
  std::ofstream(d + "/r.mat", std::ios::binary | std::ios::app)
      .write(reinterpret_cast<const char*>(&torn), sizeof torn);
  const ResultTable t = read_results(d + "/r.mat");
  EXPECT_EQ(t.rows(), 3u);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_THAT(t.warnings[0], HasSubstr("8 bytes after data_2"));
}

TEST(ResultReader, SkipsAByteOrderMarkAndSaysAFolderIsAFolder) {
  const std::string d = folder();
  put(d + "/r.csv", "\xEF\xBB\xBFtime,x\n0,1\n");
  EXPECT_EQ(read_results(d + "/r.csv").names[0], "time");
  try {
    read_results(d);
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a folder"));
  }
}

TEST(ResultReader, ALineWithoutEndEndsWithAMessageNotAHang) {
  const std::string d = folder();
  // a header longer than the 64 MiB bound, as a device without line breaks would give
  put(d + "/r.csv", "time," + std::string((std::size_t{64} << 20) + 10, 'x'));
  try {
    read_results(d + "/r.csv");
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), HasSubstr("longer than 64 MiB"));
  }
}

TEST(ResultReader, NamesFromTheFileReachMessagesEscaped) {
  const std::string d = folder();
  put(d + "/r.csv", "time,\x1b]0;owned\x07x\n0,abc\n");
  try {
    read_results(d + "/r.csv");
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), HasSubstr("\\x1b]0;owned\\x07x"));
    EXPECT_EQ(std::string(e.what()).find('\x1b'), std::string::npos);
  }
}

TEST(ResultReader, FindsEachOfManyNamesByIndex) {
  ResultTable t;
  for (int k = 0; k < 5; ++k) t.names.push_back("v" + std::to_string(k));
  EXPECT_EQ(t.find("v3"), 3);  // a hand-made table: a scan
  t.index_names();
  EXPECT_EQ(t.find("v4"), 4);
  EXPECT_EQ(t.find("w"), -1);
}

// ---- printable

TEST(Printable, EscapesControlCharactersAndInvalidUtf8AndKeepsText) {
  EXPECT_EQ(printable("beam.u_b[2] ×10⁻³ µm"), "beam.u_b[2] ×10⁻³ µm");
  EXPECT_EQ(printable("a\x1b[2Jb"), "a\\x1b[2Jb");
  EXPECT_EQ(printable("tab\there\n"), "tab\\x09here\\x0a");
  EXPECT_EQ(printable("c1 \xC2\x9B"
                      "31m"),
            "c1 \\u009b31m");                      // U+009B, CSI
  EXPECT_EQ(printable("raw \x9b"), "raw \\x9b");   // a lone continuation byte
  EXPECT_EQ(printable("\xC0\xAF"), "\\xc0\\xaf");  // overlong '/'
  EXPECT_EQ(printable("\x7f"), "\\x7f");
  EXPECT_EQ(printable(std::string(10, 'a'), 4), "aaaa... (6 more bytes)");
  EXPECT_EQ(printable("ab€", 3), "ab... (3 more bytes)");  // a character is never cut
}

}  // namespace
}  // namespace flexframe
