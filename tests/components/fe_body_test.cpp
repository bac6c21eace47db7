// The FE body (components/fe_body.hpp): a DynBeam's own element matrices through Matrix Market
// files and back, the invariants computed from them, the same motion, and the file errors.
#include "components/fe_body.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "components/dyn_beam.hpp"
#include "components/fixed.hpp"
#include "components/forces.hpp"
#include "components/prismatic.hpp"
#include "core/assembler.hpp"
#include "tests/support.hpp"

namespace flexframe {
namespace {

using ::testing::HasSubstr;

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

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string error_of(const std::string& dir) {
  try {
    fe_body_data(read_fe_model(dir, "part"), {}, "part");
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
  write_text(dir + "/dofs.txt", "1.1\n1.2\n1.7\n");
  EXPECT_THAT(error_of(dir), HasSubstr("dofs.txt line 3: direction 7"));
  write_text(dir + "/dofs.txt", "1.1\n9.2\n");
  EXPECT_THAT(error_of(dir), HasSubstr("dofs.txt line 2: node 9 is not in nodes.txt"));
  write_fe_model(good, dir);
  write_text(dir + "/nodes.txt", "1, 0, 0\n");
  EXPECT_THAT(error_of(dir), HasSubstr("nodes.txt line 1: expected 'id, x, y, z'"));
  write_fe_model(good, dir);
  write_text(dir + "/mass.mtx",
             "%%MatrixMarket matrix coordinate real symmetric\n18 18 2\n1 1 1.0\n");
  EXPECT_THAT(error_of(dir), HasSubstr("the size line announces 2 entries, the file has 1"));
  write_text(dir + "/mass.mtx",
             "%%MatrixMarket matrix coordinate real symmetric\n18 18 1\n1 2 1.0\n");
  EXPECT_THAT(error_of(dir), HasSubstr("entry (1, 2) lies above the diagonal"));
  write_text(dir + "/mass.mtx",
             "%%MatrixMarket matrix coordinate real general\n18 18 1\n1 2 1.0\n");
  EXPECT_THAT(error_of(dir), HasSubstr("mass.mtx: not symmetric"));
  write_text(dir + "/mass.mtx", "%%MatrixMarket matrix array real general\n18 18\n");
  EXPECT_THAT(error_of(dir), HasSubstr("line 1 must be '%%MatrixMarket matrix coordinate real"));
  std::filesystem::remove(dir + "/mass.mtx");
  EXPECT_THAT(error_of(dir), HasSubstr("mass.mtx: cannot read the file"));
}

}  // namespace
}  // namespace flexframe
