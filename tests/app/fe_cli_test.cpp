// `flexframe fe` and the CalculiX recipe of docs/fe-import.md, end to end: a solid cantilever
// meshed and exported by ccx, converted by scripts/fe/ccx-to-flexframe.sh, read by flexframe,
// against beam theory and the box's closed-form inertia.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/cli_support.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

/// The number after "<name> = " in `text` (NaN when absent). (No std::regex: GCC 12 warns
/// inside it at -O1 with the sanitizers, and the build treats warnings as errors.)
double value_of(const std::string& text, const std::string& name) {
  const std::string key = name + " = ";
  const auto at = text.find(key);
  if (at == std::string::npos) return NAN;
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

/// The numbers after `key` in `text`, up to `count` of them, separated by blanks.
std::vector<double> numbers_after(const std::string& text, const std::string& key, int count) {
  std::vector<double> out;
  const auto at = text.find(key);
  if (at == std::string::npos) return out;
  std::istringstream in(text.substr(at + key.size()));
  double v = 0.0;
  while (static_cast<int>(out.size()) < count && in >> v) out.push_back(v);
  return out;
}

TEST(FeCli, ExportedBeamReadsBackAsTheBeam) {
  // the thesis beam's files: 5 elements; its first frequency with frame_b free is the clamped
  // beam's 41.13 Hz (thesis table 3: 41.13 Hz from the 5-element model's matrices)
  const std::string dir = test::scratch("_beam");
  ASSERT_EQ(test::run_cli("fe --export-beam " + dir).status, 0);
  const test::CliOutput o = test::run_cli("fe " + dir + " --frequencies 1 --modes 4");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("with rotations: second-order inertia terms lumped"));
  EXPECT_NEAR(value_of(o.out, "frequency[1]"), 41.13, 0.01);
  EXPECT_THAT(o.out, HasSubstr("body: modal, 6 static modes of frame_b + 4 normal modes"));
  const test::CliOutput bad = test::run_cli("fe " + dir + " --load 1,2,3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("--load '1,2,3': expected fx,fy,fz,tx,ty,tz (6 numbers), got 3"));
}

TEST(FeCli, CalculixCantileverAgreesWithBeamTheory) {
  // docs/fe-import.md, step by step: steel, L = 0.2 m, a = 0.02 m square, 20 × 2 × 2 C3D20
  const std::string dir = test::scratch("_ccx");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string src = FLEXFRAME_SOURCE_DIR;
  const std::string steps = "cd " + dir + " && python3 " + src +
                            "/scripts/fe/cantilever-deck.py bar.inp && OMP_NUM_THREADS=1 ccx -i "
                            "bar > ccx.log 2>&1 && bash " +
                            src + "/scripts/fe/ccx-to-flexframe.sh bar body > convert.log 2>&1";
  ASSERT_EQ(std::system(steps.c_str()), 0)
      << "the recipe failed (is calculix-ccx installed? scripts/install-deps.sh installs it): "
      << test::slurp(dir + "/ccx.log") << test::slurp(dir + "/convert.log");
  const test::CliOutput o =
      test::run_cli("fe " + dir + "/body --frequencies 1 --load 0,0,-100,0,0,0", 300);
  ASSERT_EQ(o.status, 0) << o.err;
  const double E = 210e9, nu = 0.3, rho = 7850.0, L = 0.2, a = 0.02, P = 100.0;
  const double A = a * a, I = a * a * a * a / 12.0, G = E / (2.0 * (1.0 + nu)), m = rho * A * L;
  // exact (consistent mass of undistorted quadratic bricks integrates x² exactly): mass, and
  // the box's inertia about frame_a's origin, the centre of its clamped face
  EXPECT_THAT(o.out, HasSubstr("translations only: every invariant exact"));
  EXPECT_NEAR(value_of(o.out, "mass"), m, 1e-9 * m);  // printed to 12 digits
  const std::vector<double> j = numbers_after(o.out, "inertia about frame_a's origin [kg m2]: ", 2);
  ASSERT_EQ(j.size(), 2u) << o.out;
  EXPECT_NEAR(j[0], m * (a * a + a * a) / 12.0, 1e-7 * m * a * a);
  EXPECT_NEAR(j[1], m * (L * L / 3.0 + a * a / 12.0), 1e-7 * m * L * L);
  // first bending frequency against Euler–Bernoulli, (β1·L)² = 1.8751²: L/h = 10, so shear and
  // rotary inertia lower it by 0.8 % (Timoshenko, κ = 5/6) and the mesh and the fully clamped
  // face raise it by about as much (measured 417.40 Hz against 417.76 Hz): within 1 %
  const double f_eb =
      1.875104068711961 * 1.875104068711961 / (2.0 * M_PI * L * L) * std::sqrt(E * I / (rho * A));
  EXPECT_NEAR(value_of(o.out, "frequency[1]"), f_eb, 0.01 * f_eb);
  // static tip deflection of the rigid tip face under 100 N: P·L³/(3EI) + P·L/(κ·G·A); the
  // clamped face, which also stops the Poisson contraction there, stiffens the root by about
  // 1 % at L/h = 10 (measured -1.05 %; -0.88 % on 30 × 3 × 3): within 1.5 %
  const double deflection = P * L * L * L / (3.0 * E * I) + P * L / (5.0 / 6.0 * G * A);
  EXPECT_NEAR(-value_of(o.out, "u_b[3]"), deflection, 0.015 * deflection);
  // the tip face's rotation, which pins the sign of the rigid interface's θ_b × r: a force in
  // −z turns it about +y by P·L²/(2EI) (measured −0.7 %; the same 1.5 %)
  const double slope = P * L * L / (2.0 * E * I);
  EXPECT_NEAR(value_of(o.out, "theta_b[2]"), slope, 0.015 * slope);
}

// ---- hostile input (docs/fe-import.md, "What the files may hold"; docs/errors.md)

/// A folder with the exported thesis beam (5 elements: 36 dofs, 30 coordinates once clamped).
std::string beam_folder(const std::string& suffix, const std::string& nelm = "5") {
  const std::string dir = test::scratch(suffix);
  std::filesystem::remove_all(dir);
  const test::CliOutput o = test::run_cli("fe --export-beam " + dir + " --nelm " + nelm);
  EXPECT_EQ(o.status, 0) << o.err;
  return dir;
}

/// Seconds since `start`.
double since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Runs under `ulimit -v`; AddressSanitizer reserves terabytes of address space for its shadow
// memory, so the sanitizer run excludes tests named MemoryLimit (.ci/run).
TEST(MemoryLimit, AnFeMatrixHeaderOfAHundredMillionRowsIsRefusedAtOnceInLittleMemory) {
  // a 78-byte mass.mtx claiming 1e8 × 1e8 cost 9.6 s and 2 GB before its size was compared with
  // dofs.txt; 2e9 rows under ulimit -v 3000000 ended with exit 5 and no message at all
  const std::string dir = beam_folder("_huge");
  for (const char* rows : {"100000000", "2000000000"}) {
    test::write_text(dir + "/mass.mtx",
                     std::string("%%MatrixMarket matrix coordinate real symmetric\n") + rows + " " +
                         rows + " 1\n1 1 1.0\n");
    const auto start = std::chrono::steady_clock::now();
    const test::CliOutput o = test::run_cli("fe " + dir, 60, "ulimit -v 1000000; ");
    const double took = since(start);
    EXPECT_EQ(o.status, 2) << o.err;
    EXPECT_THAT(o.err, HasSubstr(std::string("mass.mtx line 2: the size line gives ") + rows +
                                 " × " + rows + ", but dofs.txt lists 36 dofs"));
    // the process and its shell start and read six small files in about 20 ms; 3 s leaves room
    // for a loaded machine and is still a third of the 9.6 s the allocation took
    EXPECT_LT(took, 3.0) << rows;
  }
}

TEST(MemoryLimit, AnFeBodyTooLargeForTheMemoryIsReportedWithAMessage) {
  // 1500 elements, 9006 dofs: the full body's analysis is sparse and fits in 500 MB (the check
  // of frame_b's interface must not take a dense n × n copy of T, 650 MB); the modal reduction's
  // dense eigenproblem of 8994 coordinates (650 MB) cannot: exit 5, naming the stage
  const std::string dir = beam_folder("_large", "1500");
  const test::CliOutput o =
      test::run_cli("fe " + dir + " --frequencies 1 --modes 4", 120, "ulimit -v 500000; ");
  EXPECT_EQ(o.status, 5) << o.err;
  EXPECT_THAT(o.out, HasSubstr("full body, frame_b free: 9000 coordinates"));
  EXPECT_THAT(o.err, AllOf(HasSubstr("error: out of memory while reducing the FE body of "),
                           HasSubstr("(a dense eigenproblem of its 8994 interior coordinates)"),
                           HasSubstr("GiB address space (ulimit -v)")));
}

TEST(FeCli, OptionsAreRangeCheckedWithTheRuleTheyBreak) {
  const std::string dir = beam_folder("_options");
  const std::string out = test::scratch("_out");
  std::filesystem::remove_all(out);
  const std::string load = "must be a finite number from -1e15 to 1e15 ";
  const std::pair<std::string, std::string> bad[] = {
      // an int overflow: nelm -2147483648 was written, with exit 0
      {"--export-beam " + out + " --nelm 3000000000",
       "--nelm must be a whole number from 1 to 10000, got 3000000000"},
      {"--export-beam " + out + " --nelm 2.5",
       "--nelm must be a whole number from 1 to 10000, got 2.5"},
      {"--export-beam " + out + " --nelm abc",
       "--nelm must be a whole number from 1 to 10000, got 'abc' (is not a number)"},
      {"--export-beam " + out + " --modes 4",
       "--modes applies to reading a FOLDER; --export-beam only writes files"},
      {dir + " --export-beam " + out, "fe: give FOLDER or --export-beam DIR, not both"},
      {dir + " --nelm 4", "--nelm applies only with --export-beam DIR"},
      {dir + " --frequencies 3000000000",
       "--frequencies must be a whole number from 1 to 100, got 3000000000"},
      {dir + " --frequencies 0", "--frequencies must be a whole number from 1 to 100, got 0"},
      {dir + " --modes 3000000000",
       "--modes must be auto or a whole number from 1 to the body's coordinates less frame_b's "
       "six, got 3000000000"},
      {dir + " --modes 100",
       "--modes must be auto or a whole number from 1 to 24 (the body's 30 coordinates less "
       "frame_b's six), got 100"},
      {dir + " --modes 4 --f-max 100", "--modes and --f-max: give one, not both"},
      {dir + " --f-max nan", "--f-max must be a positive finite frequency [Hz], got nan"},
      // ignored before: the output read as an automatic choice at that tolerance
      {dir + " --mode-tol 0.5",
       "--mode-tol applies only with --modes auto (the target of its choice), and no --modes is "
       "given"},
      {dir + " --modes 4 --mode-tol 0.5",
       "--mode-tol applies only with --modes auto (the target "
       "of its choice), got --modes 4"},
      {dir + " --modes auto --mode-tol 2",
       "--mode-tol must be a number between 0 and 1 (exclusive), got 2"},
      // printed u_b = nan m before
      {dir + " --load nan,0,0,0,0,0", "--load 'nan,0,0,0,0,0': fx " + load + "[N], got nan"},
      {dir + " --load 0,0,0,0,0,inf", "--load '0,0,0,0,0,inf': tz " + load + "[N·m], got inf"},
      {dir + " --load 0,1e300,0,0,0,0", "fy " + load + "[N], got 1e300"},
      {dir + " --load 1,2,3,4,5,6,", "expected fx,fy,fz,tx,ty,tz (6 numbers), got 7"}};
  for (const auto& [args, message] : bad) {
    const test::CliOutput o = test::run_cli("fe " + args);
    EXPECT_EQ(o.status, 2) << args << "\n" << o.out << o.err;
    EXPECT_THAT(o.err, HasSubstr(message)) << args;
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "an export refused for its options wrote files";
}

TEST(FeCli, InputsThatAreNotRegularFilesAreRefusedWithoutWaiting) {
  // a FIFO as mass.mtx blocked `fe` until the 20 s timeout (exit 124); a directory as nodes.txt
  // read as an empty file
  const std::string dir = beam_folder("_fifo");
  std::filesystem::remove(dir + "/mass.mtx");
  ASSERT_EQ(::mkfifo((dir + "/mass.mtx").c_str(), 0600), 0);
  const test::CliOutput fifo = test::run_cli("fe " + dir, 20);
  EXPECT_EQ(fifo.status, 2) << fifo.err;
  EXPECT_THAT(fifo.err, HasSubstr("mass.mtx: is not a regular file (a FIFO, a device or a "
                                  "socket); expected a file"));
  std::filesystem::remove(dir + "/nodes.txt");
  std::filesystem::create_directory(dir + "/nodes.txt");
  const test::CliOutput d = test::run_cli("fe " + dir, 20);
  EXPECT_EQ(d.status, 2) << d.err;
  EXPECT_THAT(d.err, HasSubstr("nodes.txt: is a directory; expected a file"));
}

TEST(FeCli, ExportingOntoATargetThatIsNotARegularFileIsRefused) {
  // a FIFO in the export folder that no one reads blocked the writer (exit 124); now refused at
  // once, exit 4, and a symlinked target is followed: the file it names is written
  const std::string dir = test::scratch("_target");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir + "/mass.mtx").c_str(), 0600), 0);
  const test::CliOutput o = test::run_cli("fe --export-beam " + dir, 20);
  EXPECT_EQ(o.status, 4) << o.err;
  EXPECT_THAT(o.err, HasSubstr("mass.mtx: is a pipe (FIFO) that no process reads"));
  std::filesystem::remove(dir + "/mass.mtx");
  test::write_text(dir + "/elsewhere.txt", "old\n");
  std::filesystem::create_symlink("elsewhere.txt", dir + "/nodes.txt");
  const test::CliOutput l = test::run_cli("fe --export-beam " + dir + " --nelm 1");
  EXPECT_EQ(l.status, 0) << l.err;
  EXPECT_EQ(test::slurp(dir + "/elsewhere.txt"), "1, 0, 0, 0\n2, 1, 0, 0\n");
  EXPECT_TRUE(std::filesystem::is_symlink(dir + "/nodes.txt"));
}

TEST(FeCli, BadNumbersInTheFilesAreRefusedNotPrintedAsNan) {
  // the mass scaled by 1e300 or 1e-300 printed "frequency[1] = nan Hz" with exit 0; a NaN node
  // coordinate a centre of mass of (nan, nan, nan) m
  for (const double factor : {1e300, 1e-300}) {
    const std::string dir = beam_folder("_scaled");
    test::scale_entries(dir + "/mass.mtx", factor);
    const test::CliOutput o = test::run_cli("fe " + dir);
    EXPECT_EQ(o.status, 2) << factor << o.out;
    EXPECT_THAT(o.err, HasSubstr("the largest |entry| of each matrix must lie between 1e-50 and "
                                 "1e50 (give SI units: kg, N/m, m)"))
        << factor;
    EXPECT_THAT(o.out, Not(HasSubstr("nan")));
  }
  const std::string dir = beam_folder("_nan_node");
  test::write_text(
      dir + "/nodes.txt",
      "1, 0, 0, 0\n2, nan, 0, 0\n3, 0.4, 0, 0\n4, 0.6, 0, 0\n5, 0.8, 0, 0\n6, 1, 0, 0\n");
  const test::CliOutput o = test::run_cli("fe " + dir);
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("nodes.txt line 2: node 2's x must be a finite number of metres "
                               "from -1e6 to 1e6, got nan"));
  // and a control sequence in a file reaches the terminal escaped (here: clear the screen)
  test::write_text(dir + "/nodes.txt", "1, 0, 0, \x1b[2J\n");
  const test::CliOutput e = test::run_cli("fe " + dir);
  EXPECT_EQ(e.status, 2);
  EXPECT_THAT(e.err, AllOf(HasSubstr("'\\x1b[2J' is not a number"), Not(HasSubstr("\x1b"))));
}

}  // namespace
}  // namespace flexframe
