// The FE body (flexframe/components/fe_body.hpp): a DynBeam's own element matrices through Matrix
// Market files and back, the invariants computed from them, the same motion, and the file errors.
#include "flexframe/components/fe_body.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "flexframe/components/dyn_beam.hpp"
#include "flexframe/components/fixed.hpp"
#include "flexframe/components/forces.hpp"
#include "flexframe/components/prismatic.hpp"
#include "flexframe/core/assembler.hpp"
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
    write_text(dir + "/mass.mtx", banner + text);
    EXPECT_THAT(error_of(dir), HasSubstr(message)) << text;
  }
  write_text(dir + "/mass.mtx", "%%MatrixMarket matrix array real general\n18 18\n");
  EXPECT_THAT(error_of(dir), HasSubstr("line 1 must be '%%MatrixMarket matrix coordinate real"));
  std::filesystem::remove(dir + "/mass.mtx");
  EXPECT_THAT(error_of(dir), HasSubstr("mass.mtx: cannot read the file"));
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
