// The FE body (flexframe/components/fe_body.hpp): a DynBeam's own element matrices through Matrix
// Market files and back, the invariants computed from them, the same motion, and the file errors.
#include "flexframe/components/fe_body.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/core/assembler.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

std::string folder(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "fe_body_test_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

double max_abs(const SparseMatrixd& a) {
  return a.nonZeros() ? Eigen::MatrixXd(a).cwiseAbs().maxCoeff() : 0.0;
}

TEST(FeBody, ABeamsMatricesSurviveTheFilesExactly) {
  // 17 significant digits in the files: every double comes back bit for bit
  BeamSpec spec;
  const FeModel fe = beam_fe_model(spec);
  const std::string dir = folder("exact");
  write_fe_model(fe, dir);
  const FeModel back = read_fe_model(dir, "body");
  EXPECT_EQ(max_abs(back.M - fe.M), 0.0);
  EXPECT_EQ(max_abs(back.K - fe.K), 0.0);
  ASSERT_EQ(back.dofs.size(), fe.dofs.size());
  EXPECT_EQ(back.frame_a, fe.frame_a);
  EXPECT_EQ(back.frame_b, fe.frame_b);
  for (const auto& [id, x] : fe.nodes) EXPECT_EQ((back.nodes.at(id) - x).norm(), 0.0) << id;
}

TEST(FeBody, TheInvariantsFromABeamsMatricesAreTheBeams) {
  // What the rigid-body modes give exactly for any element: m, Ū, the inertia tensor (J_r
  // folded in), S̄, m_ff, K and the rotational coupling (antisymmetric ŪS with G_r). Compared
  // with DynBeam's own quadrature: they agree to rounding (1e-12 of each quantity's scale).
  BeamSpec spec;
  spec.nelm = 6;
  const auto beam = beam_data("beam", spec, {});
  const auto fe = fe_body_data(beam_fe_model(spec), {}, "body");
  const FlexibleInvariants &a = beam->inv, &b = fe->inv;
  ASSERT_EQ(a.n, b.n);
  EXPECT_NEAR(b.m, a.m, 1e-12 * a.m);
  EXPECT_LT((b.U - a.U).norm(), 1e-12 * a.U.norm());
  const Mat3d Ja = a.Ukl.trace() * Mat3d::Identity() - a.Ukl + a.Jr;
  const Mat3d Jb = b.Ukl.trace() * Mat3d::Identity() - b.Ukl + b.Jr;
  EXPECT_LT((Ja - Jb).norm(), 1e-12 * Ja.norm());
  EXPECT_LT((a.Sbar - b.Sbar).cwiseAbs().maxCoeff(), 1e-12 * a.Sbar.cwiseAbs().maxCoeff());
  EXPECT_LT(max_abs(a.mff - b.mff), 1e-12 * max_abs(a.mff));
  EXPECT_LT(max_abs(a.K - b.K), 1e-12 * max_abs(a.K));
  // rotational coupling rows W_k = Σ_lm ε_lkm·ŪS_ml + G_r,k
  auto coupling = [](const FlexibleInvariants& I) {
    Eigen::MatrixXd W = Eigen::MatrixXd::Zero(3, I.n);
    for (int k = 0; k < 3; ++k) {
      const Mat3d z = skew<double>(Vec3d::Unit(k));
      for (int l = 0; l < 3; ++l)
        for (int m = 0; m < 3; ++m) W.row(k) += z(l, m) * I.US[3 * m + l];
      if (I.Gr.size() != 0) W.row(k) += I.Gr.row(k);
    }
    return W;
  };
  const Eigen::MatrixXd Wa = coupling(a), Wb = coupling(b);
  EXPECT_LT((Wa - Wb).cwiseAbs().maxCoeff(), 1e-12 * Wa.cwiseAbs().maxCoeff());
  EXPECT_EQ(fe->u_b, beam->u_b);
  EXPECT_EQ(fe->theta_b, beam->theta_b);
  EXPECT_EQ((fe->p0_b - beam->p0_b).norm(), 0.0);
}

const char* const kTip[] = {"beam.u_b[1]",     "beam.u_b[2]",     "beam.u_b[3]",
                            "beam.theta_b[1]", "beam.theta_b[2]", "beam.theta_b[3]"};

/// The tip's history in the thesis's clamped beam under step loads, or driven along y at its
/// clamp (thesis tests 1 and 4), with the beam as a DynBeam or as an FE body read from `dir`.
std::map<std::string, std::vector<double>> beam_scene(bool translating, const std::string& dir,
                                                      int modes) {
  Model m;
  auto& world = m.add<World>("world", World::Params{Vec3d::Zero()});
  const RayleighDamping damping = RayleighDamping::from_ratio(0.11771, 41.13, 712.8);
  FlexibleBody* beam = nullptr;
  if (dir.empty()) {
    DynBeam::Params p;
    p.damping = damping;
    p.modes = modes;
    beam = &m.add<DynBeam>("beam", p);
  } else {
    FeBody::Params p;
    p.folder = dir;
    p.damping = damping;
    p.modes = modes;
    beam = &m.add<FeBody>("beam", p);
  }
  if (translating) {
    Prismatic::Params sp;
    sp.n = Vec3d(0, 1, 0);
    sp.axis.motion = TimeFunction::sine(0.1, 10.0);
    auto& slider = m.add<Prismatic>("slider", sp);
    m.connect(world.frame_b, slider.frame_a);
    m.connect(slider.frame_b, beam->frame_a);
  } else {
    auto& clamp = m.add<Fixed>("clamp");
    m.connect(clamp.frame_b, beam->frame_a);
    auto constant = [](const Vec3d& v) {
      return LoadFunctions{TimeFunction::constant(v(0)), TimeFunction::constant(v(1)),
                           TimeFunction::constant(v(2))};
    };
    auto& force = m.add<WorldForce>("force", WorldForce::Params{constant(Vec3d(1e3, 0, 2e3))});
    auto& torque = m.add<WorldTorque>("torque", WorldTorque::Params{constant(Vec3d(5e2, 0, 1e3))});
    m.connect(beam->frame_b, force.frame_b);
    m.connect(beam->frame_b, torque.frame_b);
  }
  const Dae dae = assemble(m, "scene");
  SolverOptions o;
  o.t_end = 0.05;
  o.dt_out = 5e-4;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  const test::Trajectory t = test::simulate_into_memory(dae, o);
  std::map<std::string, std::vector<double>> tip;
  for (const char* name : kTip)
    for (std::size_t k = 0; k < t.t.size(); ++k) tip[name].push_back(t(name, k));
  return tip;
}

TEST(FeBody, ABeamReadFromFilesMovesAsTheDynBeam) {
  // Clamped under step loads and driven along y at its clamp, damped, full and with six
  // normal modes. Only m_ff, K, C, S̄ and the port act when frame_a does not rotate, and those
  // are the beam's to rounding, so the histories agree to what two runs of the same equations
  // at rtol 1e-10 may differ by (1e-8 of the peak).
  const std::string dir = folder("motion");
  write_fe_model(beam_fe_model(BeamSpec{}), dir);
  for (bool translating : {false, true})
    for (int modes : {0, 6}) {
      auto a = beam_scene(translating, "", modes);
      auto b = beam_scene(translating, dir, modes);
      for (const char* name : kTip) {
        ASSERT_EQ(a[name].size(), b[name].size());
        double peak = 0.0, worst = 0.0;
        for (std::size_t k = 0; k < a[name].size(); ++k) {
          peak = std::max(peak, std::abs(a[name][k]));
          worst = std::max(worst, std::abs(a[name][k] - b[name][k]));
        }
        EXPECT_LE(worst, 1e-8 * peak + 1e-15)
            << name << (translating ? ", translating" : ", loaded") << ", modes " << modes;
      }
    }
}

std::string error_of(const std::string& dir) {
  try {
    fe_body_data(read_fe_model(dir, "part"), {}, "part");
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "accepted";
}

std::string data_error_of(const FeModel& fe) {
  try {
    fe_body_data(fe, {}, "part");
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(FeBody, BadFilesAreNamedWithTheLineAndTheValue) {
  BeamSpec spec;
  spec.nelm = 2;
  const FeModel good = beam_fe_model(spec);
  const std::string dir = folder("bad");
  write_fe_model(good, dir);
  EXPECT_EQ(error_of(dir), "accepted");
  {
    FeModel m = good;  // frame_b shares frame_a's node
    m.frame_b = {1};
    write_fe_model(m, dir);
    EXPECT_THAT(error_of(dir), HasSubstr("node 1 belongs to both frame_a and frame_b"));
  }
  {
    FeModel m = good;  // the stiffness of a clamped export: resists the rigid motions
    m.K.coeffRef(0, 0) += 1e9;
    write_fe_model(m, dir);
    EXPECT_THAT(error_of(dir), HasSubstr("stiffness.mtx resists a rigid translation along x"));
  }
  write_fe_model(good, dir);
  test::write_text(dir + "/dofs.txt", "1.1\n1.2\n1.7\n");
  EXPECT_THAT(error_of(dir), HasSubstr("dofs.txt line 3: direction 7"));
  test::write_text(dir + "/dofs.txt", "1.1\n9.2\n");
  EXPECT_THAT(error_of(dir), HasSubstr("dofs.txt line 2: node 9 is not in nodes.txt"));
  write_fe_model(good, dir);
  test::write_text(dir + "/nodes.txt", "1, 0, 0\n");
  EXPECT_THAT(error_of(dir), HasSubstr("nodes.txt line 1: expected 'id, x, y, z'"));
  write_fe_model(good, dir);
  const std::string banner = "%%MatrixMarket matrix coordinate real ";
  const std::pair<const char*, const char*> bad_matrices[] = {
      {"symmetric\n18 18 2\n1 1 1.0\n", "the size line announces 2 entries, the file has 1"},
      {"symmetric\n18 18 1\n1 2 1.0\n", "entry (1, 2) lies above the diagonal"},
      {"general\n18 18 1\n1 2 1.0\n", "mass.mtx: not symmetric"},
      // what MarketIO's sscanf would take silently
      {"symmetric\n18 18 1\n1 1\n", "line 3: expected 'row column value', got '1 1'"},
      {"symmetric\n18 18 1\n1 1 1.5D+03\n", "line 3: value '1.5D+03'"},
      {"symmetric\n18 18 2\n1 1 1\n\n2 2 1\n", "line 4: a blank line among the entries"}};
  for (const auto& [text, message] : bad_matrices) {
    test::write_text(dir + "/mass.mtx", banner + text);
    EXPECT_THAT(error_of(dir), HasSubstr(message)) << text;
  }
  test::write_text(dir + "/mass.mtx", "%%MatrixMarket matrix array real general\n18 18\n");
  EXPECT_THAT(error_of(dir), HasSubstr("line 1 must be '%%MatrixMarket matrix coordinate real"));
  std::filesystem::remove(dir + "/mass.mtx");
  EXPECT_THAT(error_of(dir), HasSubstr("mass.mtx: cannot read the file"));
}

// ---- hostile files: the rules of docs/fe-import.md, "What the files may hold"

/// A folder with the files of a 2-element beam (3 nodes, 18 dofs), to be spoilt one at a time.
std::string good_folder(const std::string& name) {
  BeamSpec spec;
  spec.nelm = 2;
  const std::string dir = folder(name);
  write_fe_model(beam_fe_model(spec), dir);
  return dir;
}

const std::string kBanner = "%%MatrixMarket matrix coordinate real symmetric\n";

TEST(FeBody, AMatrixSizeIsCheckedAgainstTheDofMapBeforeAnythingIsAllocated) {
  // a 78-byte mass.mtx whose size line claims 1e8 × 1e8: refused at that line, before the
  // 400 MB of column pointers that Eigen's reader allocated first (9.6 s and 2 GB before)
  const std::string dir = good_folder("huge_header");
  test::write_text(dir + "/mass.mtx", kBanner + "100000000 100000000 1\n1 1 1.0\n");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(error_of(dir), HasSubstr("mass.mtx line 2: the size line gives 100000000 × "
                                       "100000000, but dofs.txt lists 18 dofs: the matrix must "
                                       "be 18 × 18 (a row and a column per dof)"));
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  // six small files take about a millisecond; 2 s leaves room for a loaded machine and the
  // sanitizers, and is still well below the 9.6 s of the allocation
  EXPECT_LT(took.count(), 2.0);
  // more entries than the rest of the file, or the lower triangle, can hold (room is made
  // for at most what the file's bytes can hold)
  test::write_text(dir + "/mass.mtx", kBanner + "18 18 100\n1 1 1.0\n");
  EXPECT_THAT(error_of(dir), HasSubstr("the size line announces 100 entries, the file has 1"));
  test::write_text(dir + "/mass.mtx", kBanner + "18 18 172\n");
  EXPECT_THAT(error_of(dir), HasSubstr("more than the 171 of the lower triangle of a 18 × 18"));
  // the other matrix against the same count: a 5-element beam's stiffness
  const std::string other = good_folder("huge_header_other");
  write_fe_model(beam_fe_model(BeamSpec{}), other);
  std::filesystem::remove_all(dir);
  std::filesystem::copy(good_folder("huge_header_again"), dir);
  std::filesystem::copy_file(other + "/stiffness.mtx", dir + "/stiffness.mtx",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_THAT(error_of(dir), HasSubstr("stiffness.mtx line 2: the size line gives 36 × 36, but "
                                       "dofs.txt lists 18 dofs"));
}

TEST(FeBody, EntriesMustBeFiniteEachGivenOnceAndEachMatrixOfAUsableScale) {
  const std::string dir = good_folder("entries");
  const std::pair<std::string, const char*> bad[] = {
      {"18 18 1\n1 1 nan\n", "mass.mtx line 3: value nan: every entry must be finite"},
      {"18 18 1\n1 1 -inf\n", "mass.mtx line 3: value -inf: every entry must be finite"},
      {"18 18 1\n1 1 1e400\n", "mass.mtx line 3: value '1e400' is out of range"},
      // Eigen's reader added the two silently
      {"18 18 2\n1 1 1.0\n1 1 2.0\n", "line 4: entry (1, 1) given twice (first on line 3)"},
      {"18 18 1\n19 1 1.0\n", "line 3: entry (19, 1) lies outside the 18 × 18 matrix"},
      {"18 18 1\n-1 1 1.0\n", "line 3: entry (-1, 1) lies outside the 18 × 18 matrix"}};
  for (const auto& [text, message] : bad) {
    test::write_text(dir + "/mass.mtx", kBanner + text);
    EXPECT_THAT(error_of(dir), HasSubstr(message)) << text;
  }
  // scaled by 1e±300 the matrices gave "nan Hz": refused with the rule and its reason
  for (const double factor : {1e300, 1e-300}) {
    write_fe_model(beam_fe_model([] {
                     BeamSpec b;
                     b.nelm = 2;
                     return b;
                   }()),
                   dir);
    test::scale_entries(dir + "/mass.mtx", factor);
    const std::string e = error_of(dir);
    EXPECT_THAT(e, HasSubstr("mass.mtx line ")) << factor;
    EXPECT_THAT(e, HasSubstr("is the largest; the largest |entry| of each matrix must lie between "
                             "1e-50 and 1e50 (give SI units: kg, N/m, m): the eigen-analysis "
                             "multiplies up to five entries"))
        << factor;
  }
  // the same rule for a model made by a program
  BeamSpec spec;
  spec.nelm = 2;
  FeModel m = beam_fe_model(spec);
  m.M *= 1e300;
  EXPECT_THAT(data_error_of(m), HasSubstr("part: the mass matrix's largest |entry| is "));
  m = beam_fe_model(spec);
  m.K.coeffRef(0, 0) = NAN;
  EXPECT_THAT(data_error_of(m), HasSubstr("part: the stiffness matrix's entry (1, 1) is nan"));
}

TEST(FeBody, NodeCoordinatesMustBeFiniteAndWithinAThousandKilometres) {
  // a NaN coordinate gave a centre of mass of (nan, nan, nan) m and was accepted
  const std::string dir = good_folder("coordinates");
  const std::pair<const char*, const char*> bad[] = {
      {"2, nan, 0, 0",
       "nodes.txt line 2: node 2's x must be a finite number of metres from -1e6 "
       "to 1e6, got nan"},
      {"2, 0, inf, 0", "node 2's y must be a finite number of metres from -1e6 to 1e6, got inf"},
      {"2, 0, 0, -2e6", "node 2's z must be a finite number of metres from -1e6 to 1e6, got -2e6"},
      {"2, 0, 0, 1e999", "node 2's z '1e999' is out of range"}};
  for (const auto& [line, message] : bad) {
    test::write_text(dir + "/nodes.txt", std::string("1, 0, 0, 0\n") + line + "\n3, 1, 0, 0\n");
    EXPECT_THAT(error_of(dir), HasSubstr(message)) << line;
  }
  BeamSpec spec;
  spec.nelm = 2;
  FeModel m = beam_fe_model(spec);
  m.nodes[2](0) = NAN;
  EXPECT_THAT(data_error_of(m), HasSubstr("part: node 2's x must be a finite number of metres"));
}

TEST(FeBody, NodeIdsAreWholeNumbersFromOneEachGivenOnce) {
  const std::string dir = good_folder("ids");
  const std::string rule = "a node id must be a whole number from 1 to 2147483647, got ";
  const std::pair<std::pair<const char*, const char*>, std::string> bad[] = {
      {{"nodes.txt", "-1, 0, 0, 0\n"}, "nodes.txt line 1: " + rule + "'-1'"},
      {{"nodes.txt", "0, 0, 0, 0\n"}, "nodes.txt line 1: " + rule + "'0'"},
      {{"nodes.txt", "3000000000, 0, 0, 0\n"}, "nodes.txt line 1: " + rule + "'3000000000'"},
      {{"nodes.txt", "1, 0, 0, 0\n# the same again\n1, 1, 0, 0\n"},
       "nodes.txt line 3: node 1 given twice (first on line 1)"},
      {{"dofs.txt", "99999999999999999999.1\n"}, "dofs.txt line 1: " + rule},
      {{"dofs.txt", "1.1\n1.1\n"}, "dofs.txt line 2: dof 1.1 given twice (first on line 1)"},
      {{"dofs.txt", "1.-1\n"}, "dofs.txt line 1: direction -1 (1..3 translate"},
      {{"frame_b.txt", "3\n3\n"}, "frame_b.txt line 2: node 3 listed twice (first on line 1)"},
      {{"frame_a.txt", "1, -5\n"}, "frame_a.txt line 1: " + rule + "'-5'"}};
  for (const auto& [file, message] : bad) {
    write_fe_model(beam_fe_model([] {
                     BeamSpec b;
                     b.nelm = 2;
                     return b;
                   }()),
                   dir);
    test::write_text(dir + "/" + file.first, file.second);
    EXPECT_THAT(error_of(dir), HasSubstr(message)) << file.first << ": " << file.second;
  }
}

TEST(FeBody, EachFileMustBeARegularFileThatIsNotEmptyWithLinesOfAtMostOneMebibyte) {
  const std::string dir = good_folder("kinds");
  const std::string copy = folder("kinds_copy");
  std::filesystem::copy(dir, copy);
  // a directory where a file belongs read as an empty set ("need at least one node each")
  std::filesystem::remove(dir + "/frame_a.txt");
  std::filesystem::create_directory(dir + "/frame_a.txt");
  EXPECT_THAT(error_of(dir), HasSubstr("frame_a.txt: is a directory; expected a file"));
  std::filesystem::remove(dir + "/frame_a.txt");
  // a symlink is followed
  std::filesystem::create_symlink(copy + "/frame_a.txt", dir + "/frame_a.txt");
  EXPECT_EQ(error_of(dir), "accepted");
  // empty files
  const std::pair<const char*, const char*> empty[] = {
      {"frame_b.txt", "frame_b.txt: lists no node; give frame_b's node ids"},
      {"nodes.txt", "nodes.txt: holds no node line"},
      {"dofs.txt", "dofs.txt: lists no dof"},
      {"mass.mtx", "mass.mtx: is empty; expected a Matrix Market file"}};
  for (const auto& [file, message] : empty) {
    test::write_text(dir + "/" + file, "");
    EXPECT_THAT(error_of(dir), HasSubstr(message)) << file;
    std::filesystem::copy_file(copy + "/" + file, dir + "/" + file,
                               std::filesystem::copy_options::overwrite_existing);
  }
  // a line of 2 MiB, blanks after a good node line: taken whole and trimmed before
  test::write_text(dir + "/nodes.txt", "1, 0, 0, 0" + std::string(2 << 20, ' ') + "\n");
  EXPECT_THAT(error_of(dir),
              HasSubstr("nodes.txt line 1: longer than 1048576 bytes, the longest line a file of "
                        "an FE folder may hold"));
  // the folder itself
  EXPECT_THAT(error_of(dir + "_none"), HasSubstr("_none: no such folder"));
  EXPECT_THAT(error_of(copy + "/nodes.txt"), HasSubstr("nodes.txt: is not a folder"));
}

TEST(FeBody, ControlCharactersFromTheFilesReachMessagesEscaped) {
  // an escape sequence in a file (here one that retitles the terminal) is shown, not sent
  const std::string dir = good_folder("escapes");
  test::write_text(dir + "/nodes.txt", "1, 0, 0, \x1b]0;owned\x07\n");
  const std::string e = error_of(dir);
  EXPECT_THAT(e, HasSubstr("node 1's z '\\x1b]0;owned\\x07' is not a number"));
  EXPECT_THAT(e, Not(HasSubstr("\x1b")));
  write_fe_model(beam_fe_model(BeamSpec{}), dir);
  test::write_text(dir + "/mass.mtx", "%%MatrixMarket \x9b" + std::string(1000, 'a') + "\n");
  EXPECT_THAT(error_of(dir), AllOf(Not(HasSubstr("\x9b")), HasSubstr("more bytes)")));
}

TEST(FeBody, AModelMadeByAProgramIsCheckedAsTheFilesAre) {
  // a dof whose node has no coordinates threw std::out_of_range (an internal error) before
  BeamSpec spec;
  spec.nelm = 2;
  const FeModel good = beam_fe_model(spec);
  FeModel m = good;
  m.dofs[3].node = 9;
  EXPECT_THAT(data_error_of(m), HasSubstr("part: dof 9.4: node 9 has no coordinates"));
  m = good;
  m.dofs[3].direction = 7;
  EXPECT_THAT(data_error_of(m), HasSubstr("part: dof 1.7: direction must be 1 to 6"));
  m = good;
  m.dofs[3] = m.dofs[2];
  EXPECT_THAT(data_error_of(m), HasSubstr("part: dof 1.3 given twice"));
  m = good;
  m.K.conservativeResize(18, 17);
  EXPECT_THAT(data_error_of(m), HasSubstr("part: the stiffness matrix is 18 × 17, the dof map "
                                          "has 18 dofs"));
  m = good;
  m.M.coeffRef(0, 1) += 1.0;
  EXPECT_THAT(data_error_of(m), HasSubstr("part: the mass matrix is not symmetric"));
  // and an exported beam's elements
  spec.nelm = -2147483647 - 1;
  EXPECT_THROW(beam_fe_model(spec), ParameterError);
}

TEST(FeBody, ExportingIntoAPathThatIsNotAFolderIsAWriteError) {
  const std::string dir = good_folder("export");
  try {
    write_fe_model(beam_fe_model(BeamSpec{}), dir + "/nodes.txt");
    ADD_FAILURE() << "accepted";
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nodes.txt: exists and is not a folder"));
  }
  std::filesystem::remove(dir + "/mass.mtx");
  std::filesystem::create_directory(dir + "/mass.mtx");
  try {
    write_fe_model(beam_fe_model(BeamSpec{}), dir);
    ADD_FAILURE() << "accepted";
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr("mass.mtx: is a folder"));
  }
}

/// Two 8-node bricks of side h along x, nodes (i·h, j·h, k·h), i = 0..2, j, k = 0..1: the
/// consistent trilinear mass (ρ·m1 ⊗ m1 ⊗ m1 per brick, m1 = h/6·[2 1; 1 2]) and, as stiffness,
/// bars between every two nodes of a brick (free of rigid motion, stable once a face is held).
/// frame_a: the face x = 0; frame_b: the face x = 2h.
FeModel two_bricks(double h, double rho) {
  FeModel fe;
  auto id = [](int i, int j, int k) { return 1 + i + 3 * (j + 2 * k); };
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        fe.nodes[id(i, j, k)] = Vec3d(i * h, j * h, k * h);
        if (i == 0) fe.frame_a.push_back(id(i, j, k));
        if (i == 2) fe.frame_b.push_back(id(i, j, k));
      }
  std::map<int, int> first;
  for (const auto& [node, x] : fe.nodes) {
    first[node] = static_cast<int>(fe.dofs.size());
    for (int d = 1; d <= 3; ++d) fe.dofs.push_back({node, d});
  }
  const int n = static_cast<int>(fe.dofs.size());
  std::vector<Eigen::Triplet<double>> m, k;
  const double m1[2][2] = {{h / 3, h / 6}, {h / 6, h / 3}};
  for (int e = 0; e < 2; ++e) {
    std::vector<std::array<int, 3>> corners;
    for (int kk = 0; kk < 2; ++kk)
      for (int jj = 0; jj < 2; ++jj)
        for (int ii = 0; ii < 2; ++ii) corners.push_back({ii, jj, kk});
    for (const auto& a : corners)
      for (const auto& b : corners) {
        const int na = id(e + a[0], a[1], a[2]), nb = id(e + b[0], b[1], b[2]);
        const double mab = rho * m1[a[0]][b[0]] * m1[a[1]][b[1]] * m1[a[2]][b[2]];
        for (int d = 0; d < 3; ++d) m.emplace_back(first[na] + d, first[nb] + d, mab);
        if (na >= nb) continue;
        const Vec3d dx = fe.nodes[nb] - fe.nodes[na];
        const Eigen::Matrix3d kb = 1e9 / dx.norm() * dx.normalized() * dx.normalized().transpose();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            k.emplace_back(first[na] + r, first[na] + c, kb(r, c));
            k.emplace_back(first[nb] + r, first[nb] + c, kb(r, c));
            k.emplace_back(first[na] + r, first[nb] + c, -kb(r, c));
            k.emplace_back(first[nb] + r, first[na] + c, -kb(r, c));
          }
      }
  }
  fe.M.resize(n, n);
  fe.K.resize(n, n);
  fe.M.setFromTriplets(m.begin(), m.end());
  fe.K.setFromTriplets(k.begin(), k.end());
  return fe;
}

TEST(FeBody, ASolidsInvariantsCarryALinearFieldExactly) {
  // Trilinear bricks reproduce a linear field p = G·x0 exactly, so the second moment of the
  // deformed body from the invariants, P(q) = Ū_kl + ŪS·q + (ŪS·q)ᵀ + qᵀ·S̄_kl·q (the P of
  // FlexibleBody::integrals), must be G·Ū·Gᵀ for every admissible one: a stretch u = s·x·e_x
  // and a shear u = s·x·e_y (zero on frame_a's face, a rigid translation of frame_b's). And m,
  // Ū, the inertia are the box's: m = ρ·2h³, Ū = m·(h, h/2, h/2).
  const double h = 0.1, rho = 7850.0;
  const FeModel fe = two_bricks(h, rho);
  const auto data = fe_body_data(fe, {}, "bricks");
  const FlexibleInvariants& I = data->inv;
  const double m = rho * 2 * h * h * h;
  EXPECT_NEAR(I.m, m, 1e-12 * m);
  EXPECT_LT((I.U - m * Vec3d(h, h / 2, h / 2)).norm(), 1e-12 * m * h);
  // the box's second moments about the corner: ∫x² = m·(2h)²/3, ∫y² = ∫z² = m·h²/3, ∫xy = m·h·h/2
  Mat3d U;
  U << m * 4 * h * h / 3, m * h * h / 2, m * h * h / 2, m * h * h / 2, m * h * h / 3, m * h * h / 4,
      m * h * h / 2, m * h * h / 4, m * h * h / 3;
  EXPECT_LT((I.Ukl - U).norm(), 1e-12 * U.norm());
  const int ni = data->u_b[0];  // the middle face's 4 nodes, then frame_b's six
  ASSERT_EQ(ni, 12);
  for (int direction : {0, 1}) {
    const double s = 0.05;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(I.n);
    // interior nodes in file order (ids 2, 5, 8, 11: x = h), 3 dofs each
    for (int a = 0; a < 4; ++a) q(3 * a + direction) = s * h;
    q(data->u_b[direction]) = s * 2 * h;
    Mat3d P;
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l)
        P(k, l) = I.Ukl(k, l) + I.US[3 * k + l].dot(q) + I.US[3 * l + k].dot(q) +
                  q.dot(I.Skl[3 * k + l] * q);
    Mat3d G = Mat3d::Identity();
    G(direction, 0) += s;
    EXPECT_LT((P - G * U * G.transpose()).norm(), 1e-12 * U.norm()) << "direction " << direction;
  }
  // a single node at frame_b carries no rotation, and a missing translation is named
  FeModel one = fe;
  one.frame_b = {3};
  EXPECT_THROW(fe_body_data(one, {}, "bricks"), ParameterError);
  try {
    fe_body_data(one, {}, "bricks");
  } catch (const ParameterError& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame_b's 1 nodes do not fix all six of its dofs"));
  }
}

}  // namespace
}  // namespace flexframe
