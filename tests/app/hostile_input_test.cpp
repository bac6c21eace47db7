// The catalogue of what a careless user or an attacker can do to `flexframe` through its files
// and options, by class (docs/errors.md): data loss, wrong exit status, hangs, terminal
// injection and unclear messages. Each case failed before the writers and readers were made to
// follow one rule (core/output_file.hpp); the FE import's cases are in fe_cli_test.cpp, the scene
// files' in scene_cli_test.cpp. Device nodes and pipes are made here in the test's own folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "flexframe/core/results.hpp"
#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

constexpr int kInput = 2, kWrite = 4;  // docs/errors.md

/// A fresh, empty folder for the running test.
std::string folder() {
  const std::string dir = test::scratch(".d");
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void put(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

bool is_char_device(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

/// A character device (major 1: /dev/null is 3, /dev/zero 5, /dev/full 7) in `dir`, as root.
std::string device(const std::string& dir, const std::string& name, unsigned minor) {
  const std::string p = dir + "/" + name;
  EXPECT_EQ(::mknod(p.c_str(), S_IFCHR | 0666, makedev(1, minor)), 0) << "mknod needs root";
  return p;
}

/// A small complete result of the pendulum, made by flexframe itself.
std::string pendulum_result(const std::string& dir) {
  const std::string r = dir + "/r.csv";
  const test::CliOutput o = test::run_cli("run Pendulum --t-end 0.05 --quiet --out " + r);
  EXPECT_EQ(o.status, 0) << o.err;
  return r;
}

// ---- data loss

TEST(DataLoss, ALinkedOutIsFollowedAndItsFileReplacedNotAppendedTo) {
  const std::string d = folder();
  put(d + "/t.csv", "time,x\n0,42\n");
  fs::create_symlink("t.csv", d + "/l.csv");
  const test::CliOutput o =
      test::run_cli("run Pendulum --t-end 0.01 --vars rev.phi --quiet --out " + d + "/l.csv");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(fs::is_symlink(d + "/l.csv"));
  const std::string t = test::slurp(d + "/t.csv");
  EXPECT_EQ(t.rfind("time,rev.phi\n", 0), 0u) << t;
  EXPECT_EQ(t.find("time", 1), std::string::npos) << "a second header: appended to";
  EXPECT_EQ(t.find("42"), std::string::npos);
}

TEST(DataLoss, AFailingRunThroughALinkLeavesTheEarlierCompleteResult) {
  const std::string d = folder();
  const std::string r = pendulum_result(d);
  const std::string before = test::slurp(r);
  fs::create_symlink("r.csv", d + "/l.csv");
  const test::CliOutput o =
      test::run_cli("run Pendulum --t-end 1 --max-steps 40 --out " + d + "/l.csv");
  EXPECT_EQ(o.status, 3) << o.err;
  EXPECT_EQ(test::slurp(r), before);
  EXPECT_TRUE(fs::exists(d + "/r.incomplete.csv")) << "the failed run's rows are kept";
}

TEST(DataLoss, ASecondRunToTheSameOutIsRefusedWhileTheFirstRuns) {
  const std::string d = folder();
  const std::string r = d + "/r.csv";
  // undamped, so BDF follows the beam's fast modes: a minute or more, long enough to overlap
  const pid_t first = test::spawn(
      {"run", "ForceXZTorqueXZ", "--set", "zeta=0", "--t-end", "1", "--quiet", "--out", r},
      d + "/first.log");
  ASSERT_GT(first, 0);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(d + "/r.incomplete.csv") && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(d + "/r.incomplete.csv"));
  const test::CliOutput second = test::run_cli("run Pendulum --t-end 0.01 --quiet --out " + r);
  kill(first, SIGTERM);
  EXPECT_EQ(test::wait_for(first, 60), 128 + SIGTERM);
  EXPECT_EQ(second.status, kWrite) << second.err;
  EXPECT_THAT(second.err, HasSubstr("another run is writing it"));
  // the first run's rows are its own: ForceXZTorqueXZ's header, not the pendulum's
  EXPECT_THAT(test::slurp(d + "/r.incomplete.csv"), HasSubstr("beam."));
  EXPECT_FALSE(fs::exists(r));
}

TEST(DataLoss, ViewAndPlotRefuseToReplaceTheirInputUnderAnyName) {
  const std::string d = folder();
  const std::string r = pendulum_result(d);
  const std::string before = test::slurp(r);
  fs::create_symlink("r.csv", d + "/l.csv");
  for (const std::string& out :
       {d + "/./r.csv", d + "/l.csv", d + "/../" + fs::path(d).filename().string() + "/r.csv"}) {
    const test::CliOutput v = test::run_cli("view " + r + " --out " + out);
    EXPECT_EQ(v.status, kInput) << out << "\n" << v.err;
    EXPECT_THAT(v.err, HasSubstr("is the input"));
    const test::CliOutput p = test::run_cli("plot " + r + " rev.phi --out " + out);
    EXPECT_EQ(p.status, kInput) << out << "\n" << p.err;
    EXPECT_EQ(test::slurp(r), before);
  }
}

TEST(DataLoss, ARunRefusesToReplaceItsOwnSceneFile) {
  const std::string d = folder();
  const std::string scene = d + "/s.json";
  fs::copy_file(std::string(FLEXFRAME_SOURCE_DIR) + "/models/scenes/ForceXZTorqueXZ.json", scene);
  const std::string before = test::slurp(scene);
  for (const std::string& cmd : {std::string("run "), std::string("static ")}) {
    const test::CliOutput o = test::run_cli(cmd + scene + " --t-end 0.001 --out " + scene);
    EXPECT_EQ(o.status, kInput) << cmd << o.err;
    EXPECT_EQ(test::slurp(scene), before);
  }
}

TEST(DataLoss, ALinkAnotherUserLeftInAFolderOfOursIsNotFollowed) {
  const std::string d = folder();
  put(d + "/victim.txt", "not flexframe's\n");
  const std::string link = d + "/r.csv";
  fs::create_symlink("victim.txt", link);
  ASSERT_EQ(::lchown(link.c_str(), 12345, 12345), 0) << "lchown needs root";
  const test::CliOutput o = test::run_cli("run Pendulum --t-end 0.01 --out " + link);
  EXPECT_EQ(o.status, kWrite) << o.err;
  EXPECT_THAT(o.err, HasSubstr("is a link of user 12345"));
  EXPECT_EQ(test::slurp(d + "/victim.txt"), "not flexframe's\n");
}

TEST(DataLoss, ALinkPlantedAsTheIncompleteFileIsRefusedNotWrittenThrough) {
  const std::string d = folder();
  put(d + "/victim.txt", "keep\n");
  fs::create_symlink("victim.txt", d + "/r.incomplete.csv");
  const test::CliOutput o = test::run_cli("run Pendulum --t-end 0.01 --out " + d + "/r.csv");
  EXPECT_EQ(o.status, kWrite) << o.err;
  EXPECT_THAT(o.err, HasSubstr("r.incomplete.csv: is a link"));
  EXPECT_EQ(test::slurp(d + "/victim.txt"), "keep\n");
}

TEST(DataLoss, WritersPutTheirBytesIntoADeviceNodeNeverReplaceIt) {
  const std::string d = folder();
  const std::string r = pendulum_result(d);
  const std::string null = device(d, "null", 3), full = device(d, "full", 7);
  // a plot's format comes from its name: through a link p.svg -> null
  fs::create_symlink("null", d + "/p.svg");
  for (const std::string& args :
       {"view " + r + " --out " + null, "plot " + r + " rev.phi --out " + d + "/p.svg",
        "run Pendulum --t-end 0.01 --out " + null}) {
    const test::CliOutput ok = test::run_cli(args);
    EXPECT_EQ(ok.status, 0) << args << "\n" << ok.err;
    EXPECT_TRUE(is_char_device(null)) << args << " replaced the device node";
  }
  const test::CliOutput o = test::run_cli("view " + r + " --out " + full);
  EXPECT_EQ(o.status, kWrite) << o.err;
  EXPECT_THAT(o.err, HasSubstr("No space left on device"));
  EXPECT_TRUE(is_char_device(full));
  // a disk is refused, never opened
  const std::string disk = d + "/disk";
  ASSERT_EQ(::mknod(disk.c_str(), S_IFBLK | 0600, makedev(7, 0)), 0);
  const test::CliOutput b = test::run_cli("view " + r + " --out " + disk);
  EXPECT_EQ(b.status, kWrite);
  EXPECT_THAT(b.err, HasSubstr("block device"));
}

TEST(DataLoss, AKilledRunsTornLastRowIsLeftOutWithAWarningNotTheWholeFile) {
  const std::string d = folder();
  const std::string r = pendulum_result(d);
  std::string rows = test::slurp(r);
  const std::string torn = d + "/torn.incomplete.csv";
  put(torn, rows + "0.06,0.4");  // SIGKILL mid-row: a partial row without its line break
  const test::CliOutput o = test::run_cli("plot " + torn + " rev.phi --out " + d + "/p.svg");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("is cut short"));
  EXPECT_TRUE(fs::exists(d + "/p.svg"));
  // cut inside a number, the row still parses ("3.14159" of 3.14159265): in an incomplete file a
  // last line without its line break is left out all the same
  put(torn, "time,x\n0,1\n0.01,2.5\n0.02,3.14159");
  const ResultTable t = read_results(torn);
  EXPECT_EQ(t.rows(), 2u);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_THAT(t.warnings[0], HasSubstr("no line break"));
  // no temporary of the plots is left beside them
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
}

TEST(DataLoss, AnEmptyOutIsRefusedNotReplacedByADefault) {
  const std::string d = folder();
  for (const std::string& args :
       {std::string("run Pendulum --out ''"), std::string("thesis --out ''"),
        std::string("run Pendulum --t-end ''")}) {
    const test::CliOutput o = test::run_cli(args);
    EXPECT_EQ(o.status, kInput) << args << "\n" << o.err;
    EXPECT_THAT(o.err, HasSubstr("an empty value")) << args;
    EXPECT_THAT(o.out, Not(HasSubstr("CSV files in /"))) << args;
  }
}

// ---- wrong exit status

TEST(ExitStatus, AResultWithNoFiniteValueToPlotIsBadInput) {
  const std::string d = folder();
  put(d + "/n.csv", "time,x\n0,nan\n0.1,inf\n");
  const test::CliOutput o = test::run_cli("plot " + d + "/n.csv x --out " + d + "/n.svg");
  EXPECT_EQ(o.status, kInput) << o.err;
  EXPECT_THAT(o.err, HasSubstr("no finite value"));
}

TEST(ExitStatus, TheFileSizeLimitEndsARunWithAMessageAndExit4) {
  const std::string d = folder();
  // 20 blocks (10 or 20 KiB, by the shell) hold a few hundred of the beam's 13-column rows
  const test::CliOutput o = test::run_cli(
      "run ForceXZTorqueXZ --t-end 0.05 --quiet --out " + d + "/r.csv", 120, "ulimit -f 20; ");
  EXPECT_EQ(o.status, kWrite) << o.err;
  EXPECT_THAT(o.err, HasSubstr("File too large"));
}

TEST(ExitStatus, AnUnwritableOutIsAWriteErrorThatNamesTheFolderNotGnuplot) {
  const std::string d = folder();
  const std::string r = pendulum_result(d);
  const test::CliOutput o = test::run_cli("plot " + r + " rev.phi --out " + d + "/no/such/p.svg");
  EXPECT_EQ(o.status, kWrite) << o.err;
  EXPECT_THAT(o.err, AllOf(HasSubstr("no/such"), Not(HasSubstr("gnuplot"))));
}

// ---- hangs

TEST(Hangs, AnEndlessInputWithoutLineBreaksEndsWithAMessage) {
  const std::string d = folder();
  const std::string zero = device(d, "zero", 5);
  // 64 MiB of zeros, the bound of a line, read in seconds; a timeout of 60 s marks a hang
  const test::CliOutput o = test::run_cli("plot " + zero + " x --out " + d + "/p.svg", 60);
  EXPECT_EQ(o.status, kInput) << o.err;
  EXPECT_THAT(o.err, HasSubstr("longer than 64 MiB"));
}

TEST(Hangs, ViewOfAResultWithManyColumnsIsNotQuadratic) {
  const std::string d = folder();
  // 20,000 bodies' centres (60,000 columns): a linear name look-up took minutes for this, a
  // hashed one a second or two; the timeout of 60 s marks the difference
  std::string header = "time", row = "0";
  for (int k = 0; k < 20000; ++k)
    for (int i = 1; i <= 3; ++i) {
      header += ",b" + std::to_string(k) + ".cm.r_0[" + std::to_string(i) + "]";
      row += ",0";
    }
  put(d + "/r.csv", header + "\n" + row + "\n");
  const test::CliOutput o = test::run_cli("view " + d + "/r.csv --vtk " + d + "/vtk", 60);
  EXPECT_NE(o.status, 124) << "view hung";
  EXPECT_THAT(o.err, Not(HasSubstr("internal error")));
}

TEST(Hangs, APlotOfTooManyCurvesIsRefused) {
  const std::string d = folder();
  std::string header = "time", row = "0";
  for (int k = 0; k < 500; ++k) header += ",x" + std::to_string(k), row += ",1";
  put(d + "/r.csv", header + "\n" + row + "\n0.1" + row.substr(1) + "\n");
  const test::CliOutput o = test::run_cli("plot " + d + "/r.csv 'x*' --out " + d + "/p.svg");
  EXPECT_EQ(o.status, kInput) << o.err;
  EXPECT_THAT(o.err, HasSubstr("500 curves"));
}

// ---- silent nonsense

/// A result with one body: its centre, frame_a and mass at two rows, the centre's x at row 2 as
/// given.
std::string body_result(const std::string& dir, const std::string& mass, const std::string& x2) {
  const std::string r = dir + "/b.csv";
  put(r,
      "time,b.cm.r_0[1],b.cm.r_0[2],b.cm.r_0[3],b.frame_a.r_0[1],b.frame_a.r_0[2],"
      "b.frame_a.r_0[3],b.m\n0,1,0,0,0,0,0," +
          mass + "\n0.1," + x2 + ",0,0,0,0,0," + mass + "\n");
  return r;
}

TEST(SilentNonsense, APageIsNeverWrittenWithValuesItCannotDraw) {
  const std::string d = folder();
  // a NaN mass: drawn at a default size, with a warning, never as a NaN radius
  test::CliOutput o =
      test::run_cli("view " + body_result(d, "nan", "1") + " --out " + d + "/p.html");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("b.m is nan, not a mass"));
  EXPECT_THAT(test::slurp(d + "/p.html"), Not(HasSubstr("\"radius\":nan")));
  // a position of 1e308 m (a run that blew up): shown up to the row before
  o = test::run_cli("view " + body_result(d, "1", "1e308") + " --out " + d + "/p.html");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.err, HasSubstr("beyond 1e+09 m from t = 0.1 s on"));
  EXPECT_THAT(test::slurp(d + "/p.html"), Not(HasSubstr("1e+308")));
}

// ---- terminal injection

TEST(TerminalInjection, NamesFromAResultFileReachTheTerminalEscaped) {
  const std::string d = folder();
  put(d + "/r.csv", "time,\x1b]0;owned\x07x,\x1b[2Jy\n0,1,2\n0.1,1,2\n");
  const test::CliOutput o = test::run_cli("plot " + d + "/r.csv nothing --out " + d + "/p.svg");
  EXPECT_EQ(o.status, kInput);
  EXPECT_EQ(o.err.find('\x1b'), std::string::npos) << o.err;
  EXPECT_THAT(o.err, HasSubstr("\\x1b"));
  const test::CliOutput p = test::run_cli("plot " + d + "/r.csv '*' --out " + d + "/p.svg");
  EXPECT_EQ(p.out.find('\x1b'), std::string::npos) << p.out;
  EXPECT_EQ(p.err.find('\x1b'), std::string::npos) << p.err;
}

TEST(TerminalInjection, OptionValuesInMessagesAreEscaped) {
  const test::CliOutput o = test::run_cli("run Pendulum --t-end \"$(printf '1\\033[31m')\"", 60);
  EXPECT_EQ(o.status, kInput);
  EXPECT_EQ(o.err.find('\x1b'), std::string::npos) << o.err;
}

// ---- unclear

TEST(Unclear, AMisspeltSweepSummaryIsOneMessageBeforeAnyRun) {
  const std::string d = folder();
  const test::CliOutput o = test::run_cli(
      "sweep Pendulum --set L=1,2 --t-end 0.01 --summary "
      "rev.phii --out " +
      d + "/sw");
  EXPECT_EQ(o.status, kInput) << o.err;
  EXPECT_THAT(o.err, HasSubstr("--summary"));
  EXPECT_FALSE(fs::exists(d + "/sw"));  // nothing ran, nothing was written
}

TEST(Unclear, AnOptionTheMethodDoesNotUseIsPointedOutNotIgnored) {
  test::CliOutput o = test::run_cli("run Pendulum --dt 1e-3");
  EXPECT_EQ(o.status, kInput);
  EXPECT_THAT(o.err, HasSubstr("ida chooses its own steps"));
  o = test::run_cli("run Pendulum --method rk4 --dt 1e-4 --rho-inf 0.5");
  EXPECT_EQ(o.status, kInput);
  EXPECT_THAT(o.err, HasSubstr("only --method genalpha"));
}

TEST(Unclear, AFolderGivenAsAResultFileIsCalledAFolder) {
  const std::string d = folder();
  const test::CliOutput o = test::run_cli("plot " + d + " x");
  EXPECT_EQ(o.status, kInput);
  EXPECT_THAT(o.err, HasSubstr("is a folder"));
}

TEST(Unclear, AByteOrderMarkBeforeTheHeaderIsSkipped) {
  const std::string d = folder();
  put(d + "/r.csv", "\xEF\xBB\xBFtime,x\n0,1\n0.1,2\n");
  const test::CliOutput o = test::run_cli("plot " + d + "/r.csv x --out " + d + "/p.svg");
  EXPECT_EQ(o.status, 0) << o.err;
}

}  // namespace
}  // namespace flexframe
