#include "flexframe/components/fe_body.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <unsupported/Eigen/SparseExtra>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

/// The lines of a text file with their numbers, without blank and comment lines.
std::vector<std::pair<int, std::string>> data_lines(const std::string& path,
                                                    const std::string& owner) {
  std::ifstream in(path);
  if (!in) throw ParameterError(owner + ": cannot read " + path);
  std::vector<std::pair<int, std::string>> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == '*') continue;
    out.emplace_back(number, t);
  }
  return out;
}

/// The fields of a line separated by commas and blanks.
std::vector<std::string> fields(const std::string& line) {
  std::string s = line;
  std::replace(s.begin(), s.end(), ',', ' ');
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

int whole_number(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || v < 0 || v > 2000000000)
    throw ParameterError(where + ": '" + text + "' is not a whole number");
  return static_cast<int>(v);
}

double coordinate(const std::string& text, const std::string& where) {
  double v = 0.0;
  std::string why;
  if (!parse_number(text, v, why)) throw ParameterError(where + ": '" + text + "' " + why);
  return v;
}

/// A symmetric matrix from a Matrix Market file, through Eigen's MarketIO.
SparseMatrixd read_matrix(const std::string& path, const std::string& owner) {
  const std::string where = owner + ": " + path;
  std::ifstream in(path);
  if (!in) throw ParameterError(where + ": cannot read the file");
  std::string banner;
  std::getline(in, banner);
  std::istringstream words(banner);
  std::string w[5];
  words >> w[0] >> w[1] >> w[2] >> w[3] >> w[4];
  if (w[0] != "%%MatrixMarket" || w[1] != "matrix" || w[2] != "coordinate" ||
      (w[3] != "real" && w[3] != "integer") || (w[4] != "symmetric" && w[4] != "general"))
    throw ParameterError(where + ": line 1 must be '%%MatrixMarket matrix coordinate real " +
                         "symmetric' (or general), got '" + banner + "'");
  // A pass that checks every line before MarketIO reads the file: it reads entries with sscanf
  // and would take "1 1" (no value), "1 1 1.5D+03" (1.5) or extra fields without a word, and
  // a blank line inside the data as an entry at (−1, −1)
  std::string line;
  long rows = -1, cols = -1, entries = -1, counted = 0;
  for (int number = 2; std::getline(in, line); ++number) {
    const std::string t = trim(line);
    const std::string at = where + " line " + std::to_string(number);
    if (rows < 0 && (t.empty() || t[0] == '%')) continue;
    if (t.empty()) throw ParameterError(at + ": a blank line among the entries");
    if (t[0] == '%') throw ParameterError(at + ": a comment among the entries");
    std::istringstream fields_in(t);
    std::vector<std::string> f;
    for (std::string x; fields_in >> x;) f.push_back(x);
    if (rows < 0) {
      if (f.size() != 3)
        throw ParameterError(at + ": the size line must be 'rows columns entries', got '" + t +
                             "'");
      rows = whole_number(f[0], at);
      cols = whole_number(f[1], at);
      entries = whole_number(f[2], at);
      if (rows <= 0 || cols <= 0)
        throw ParameterError(at + ": the size line must be 'rows columns entries', got '" + t +
                             "'");
      continue;
    }
    if (f.size() != 3) throw ParameterError(at + ": expected 'row column value', got '" + t + "'");
    const long i = whole_number(f[0], at), j = whole_number(f[1], at);
    if (i < 1 || i > rows || j < 1 || j > cols)
      throw ParameterError(at + ": entry (" + f[0] + ", " + f[1] + ") lies outside the " +
                           std::to_string(rows) + " × " + std::to_string(cols) + " matrix");
    double v = 0.0;
    std::string why;
    if (!parse_number(f[2], v, why)) throw ParameterError(at + ": value '" + f[2] + "' " + why);
    ++counted;
  }
  if (rows < 0) throw ParameterError(where + ": no size line");
  if (rows != cols)
    throw ParameterError(where + ": must be square, is " + std::to_string(rows) + " × " +
                         std::to_string(cols));
  if (counted != entries)
    throw ParameterError(where + ": the size line announces " + std::to_string(entries) +
                         " entries, the file has " + std::to_string(counted));
  SparseMatrixd a;
  {
    // MarketIO reports an entry outside the matrix on std::cerr and drops it: caught here. The
    // redirection is process-wide, so models built in parallel (a sweep's threads) take turns.
    static std::mutex cerr_taken;
    const std::lock_guard<std::mutex> lock(cerr_taken);
    std::ostringstream complaints;
    std::streambuf* old = std::cerr.rdbuf(complaints.rdbuf());
    const bool ok = Eigen::loadMarket(a, path);
    std::cerr.rdbuf(old);
    if (!ok || !complaints.str().empty())
      throw ParameterError(where + ": unreadable entries (" + trim(complaints.str()) + ")");
  }
  for (int c = 0; c < a.outerSize(); ++c)
    for (SparseMatrixd::InnerIterator it(a, c); it; ++it) {
      if (!std::isfinite(it.value()))
        throw ParameterError(where + ": entry (" + std::to_string(it.row() + 1) + ", " +
                             std::to_string(c + 1) + ") is " + exact_text(it.value()));
      if (w[4] == "symmetric" && it.row() < c)
        throw ParameterError(where + ": entry (" + std::to_string(it.row() + 1) + ", " +
                             std::to_string(c + 1) +
                             ") lies above the diagonal; a symmetric file holds the lower "
                             "triangle (row >= column)");
    }
  if (w[4] == "symmetric") {
    SparseMatrixd upper = a.transpose();
    SparseMatrixd diagonal(a.rows(), a.cols());
    std::vector<Eigen::Triplet<double>> d;
    for (int c = 0; c < a.outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(a, c); it; ++it)
        if (it.row() == c) d.emplace_back(c, c, it.value());
    diagonal.setFromTriplets(d.begin(), d.end());
    a = SparseMatrixd(a + upper - diagonal);
  } else {
    // symmetric to rounding, entry by entry, then made exactly so
    const SparseMatrixd t = a.transpose();
    const double scale = a.nonZeros() ? a.coeffs().cwiseAbs().maxCoeff() : 0.0;
    const SparseMatrixd asym = a - t;
    const double worst = asym.nonZeros() ? asym.coeffs().cwiseAbs().maxCoeff() : 0.0;
    if (worst > 1e-12 * scale)
      throw ParameterError(where + ": not symmetric (max |A − Aᵀ| = " + exact_text(worst) +
                           " against max |A| = " + exact_text(scale) + ")");
    a = 0.5 * (a + t);
  }
  a.prune(0.0);
  a.makeCompressed();
  return a;
}

std::vector<int> read_node_set(const std::string& path, const std::string& owner) {
  std::vector<int> out;
  for (const auto& [number, line] : data_lines(path, owner))
    for (const std::string& f : fields(line))
      out.push_back(whole_number(f, owner + ": " + path + " line " + std::to_string(number)));
  return out;
}

/// ε_ijk
double levi_civita(int i, int j, int k) {
  return static_cast<double>((i - j) * (j - k) * (k - i)) / 2.0;
}

}  // namespace

FeModel read_fe_model(const std::string& folder, const std::string& owner) {
  FeModel fe;
  const std::string dir = folder.empty() ? std::string(".") : folder;
  fe.M = read_matrix(dir + "/mass.mtx", owner);
  fe.K = read_matrix(dir + "/stiffness.mtx", owner);
  if (fe.M.rows() != fe.K.rows())
    throw ParameterError(owner + ": mass.mtx is " + std::to_string(fe.M.rows()) + " × " +
                         std::to_string(fe.M.rows()) + ", stiffness.mtx " +
                         std::to_string(fe.K.rows()) + " × " + std::to_string(fe.K.rows()));
  for (const auto& [number, line] : data_lines(dir + "/nodes.txt", owner)) {
    const std::string where = owner + ": " + dir + "/nodes.txt line " + std::to_string(number);
    const auto f = fields(line);
    if (f.size() != 4) throw ParameterError(where + ": expected 'id, x, y, z', got '" + line + "'");
    const int id = whole_number(f[0], where);
    if (!fe.nodes
             .emplace(id, Vec3d(coordinate(f[1], where), coordinate(f[2], where),
                                coordinate(f[3], where)))
             .second)
      throw ParameterError(where + ": node " + std::to_string(id) + " given twice");
  }
  std::set<std::pair<int, int>> seen;
  for (const auto& [number, line] : data_lines(dir + "/dofs.txt", owner)) {
    const std::string where = owner + ": " + dir + "/dofs.txt line " + std::to_string(number);
    const auto dot = line.find('.');
    if (dot == std::string::npos)
      throw ParameterError(where + ": expected 'node.direction' (e.g. 12.3), got '" + line + "'");
    FeModel::Dof d{whole_number(line.substr(0, dot), where),
                   whole_number(line.substr(dot + 1), where)};
    if (d.direction < 1 || d.direction > 6)
      throw ParameterError(where + ": direction " + std::to_string(d.direction) +
                           " (1..3 translate along x, y, z; 4..6 rotate about them)");
    if (!fe.nodes.count(d.node))
      throw ParameterError(where + ": node " + std::to_string(d.node) + " is not in nodes.txt");
    if (!seen.insert({d.node, d.direction}).second)
      throw ParameterError(where + ": dof " + line + " given twice");
    fe.dofs.push_back(d);
  }
  if (static_cast<Eigen::Index>(fe.dofs.size()) != fe.M.rows())
    throw ParameterError(owner + ": dofs.txt lists " + std::to_string(fe.dofs.size()) +
                         " dofs, the matrices have " + std::to_string(fe.M.rows()) + " rows");
  fe.frame_a = read_node_set(dir + "/frame_a.txt", owner);
  fe.frame_b = read_node_set(dir + "/frame_b.txt", owner);
  return fe;
}

void write_fe_model(const FeModel& fe, const std::string& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  auto matrix = [&](const SparseMatrixd& a, const std::string& file) {
    const SparseMatrixd lower = a.triangularView<Eigen::Lower>();
    if (!Eigen::saveMarket(lower, folder + "/" + file, Eigen::Symmetric))
      throw WriteError("cannot write " + folder + "/" + file);
  };
  matrix(fe.M, "mass.mtx");
  matrix(fe.K, "stiffness.mtx");
  auto text = [&](const std::string& file, const std::string& content) {
    std::ofstream out(folder + "/" + file);
    out << content;
    if (!out) throw WriteError("cannot write " + folder + "/" + file);
  };
  std::ostringstream dofs, nodes, a, b;
  for (const FeModel::Dof& d : fe.dofs) dofs << d.node << "." << d.direction << "\n";
  nodes << std::setprecision(17);
  for (const auto& [id, x] : fe.nodes)
    nodes << id << ", " << x(0) << ", " << x(1) << ", " << x(2) << "\n";
  for (int n : fe.frame_a) a << n << "\n";
  for (int n : fe.frame_b) b << n << "\n";
  text("dofs.txt", dofs.str());
  text("nodes.txt", nodes.str());
  text("frame_a.txt", a.str());
  text("frame_b.txt", b.str());
}

std::shared_ptr<const FlexibleData> fe_body_data(const FeModel& fe, const RayleighDamping& damping,
                                                 const std::string& owner) {
  const int n = static_cast<int>(fe.dofs.size());
  if (fe.M.rows() != n || fe.K.rows() != n)
    throw ParameterError(owner + ": the matrices have " + std::to_string(fe.M.rows()) +
                         " rows, the dof map " + std::to_string(n));
  if (fe.frame_a.empty() || fe.frame_b.empty())
    throw ParameterError(owner + ": frame_a and frame_b need at least one node each (" +
                         std::to_string(fe.frame_a.size()) + " and " +
                         std::to_string(fe.frame_b.size()) + ")");
  std::set<int> on_a, on_b;
  for (int id : fe.frame_a) {
    if (!fe.nodes.count(id))
      throw ParameterError(owner + ": frame_a's node " + std::to_string(id) +
                           " is not in nodes.txt");
    on_a.insert(id);
  }
  Vec3d p_b = Vec3d::Zero();
  for (int id : fe.frame_b) {
    if (!fe.nodes.count(id))
      throw ParameterError(owner + ": frame_b's node " + std::to_string(id) +
                           " is not in nodes.txt");
    if (on_a.count(id))
      throw ParameterError(owner + ": node " + std::to_string(id) +
                           " belongs to both frame_a and frame_b");
    if (on_b.insert(id).second) p_b += fe.nodes.at(id);
  }
  p_b /= static_cast<double>(on_b.size());

  // rigid-body modes of the coordinates: unit translations, unit rotations about frame_a's origin
  Eigen::MatrixXd R_t = Eigen::MatrixXd::Zero(n, 3), R_w = Eigen::MatrixXd::Zero(n, 3);
  bool rotations = false;
  for (int i = 0; i < n; ++i) {
    const FeModel::Dof& d = fe.dofs[i];
    const Vec3d& x = fe.nodes.at(d.node);
    if (d.direction <= 3) {
      const int l = d.direction - 1;
      R_t(i, l) = 1.0;
      for (int k = 0; k < 3; ++k) R_w(i, k) = Vec3d::Unit(k).cross(x)(l);
    } else {
      rotations = true;
      R_w(i, d.direction - 4) = 1.0;
    }
  }
  // the stiffness must not resist them: free-free, in these coordinates
  {
    Eigen::MatrixXd R(n, 6);
    R << R_t, R_w;
    const double k_scale = Eigen::VectorXd(fe.K.diagonal()).cwiseAbs().maxCoeff();
    const Eigen::MatrixXd KR = fe.K * R;
    for (int c = 0; c < 6; ++c) {
      const double length = c < 3 ? 1.0 : std::max(1e-300, R.col(c).cwiseAbs().maxCoeff());
      if (KR.col(c).cwiseAbs().maxCoeff() > 1e-7 * k_scale * length)
        throw ParameterError(owner + ": stiffness.mtx resists a rigid " +
                             (c < 3 ? "translation along " : "rotation about ") +
                             std::string(1, "xyz"[c % 3]) +
                             " (|K·r| = " + exact_text(KR.col(c).cwiseAbs().maxCoeff()) +
                             " against K's diagonal " + exact_text(k_scale) +
                             "): export the free-free matrices (no boundary conditions) with "
                             "nodes.txt in the same " +
                             "coordinates (docs/fe-import.md)");
    }
  }

  // T: full dofs -> q (the other nodes' dofs in file order, then u_b, θ_b); frame_a's rows zero
  std::vector<int> interior;
  for (int i = 0; i < n; ++i)
    if (!on_a.count(fe.dofs[i].node) && !on_b.count(fe.dofs[i].node)) interior.push_back(i);
  const int ni = static_cast<int>(interior.size()), nq = ni + 6;
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < ni; ++k) t.emplace_back(interior[k], k, 1.0);
  for (int i = 0; i < n; ++i) {
    const FeModel::Dof& d = fe.dofs[i];
    if (!on_b.count(d.node)) continue;
    if (d.direction <= 3) {
      // u = u_b + θ_b × r: u_l = u_b,l + Σ ε_lkm·θ_k·r_m
      const int l = d.direction - 1;
      const Vec3d r = fe.nodes.at(d.node) - p_b;
      t.emplace_back(i, ni + l, 1.0);
      for (int k = 0; k < 3; ++k) {
        double c = 0.0;
        for (int m = 0; m < 3; ++m) c += levi_civita(l, k, m) * r(m);
        if (c != 0.0) t.emplace_back(i, ni + 3 + k, c);
      }
    } else {
      t.emplace_back(i, ni + 3 + (d.direction - 4), 1.0);
    }
  }
  SparseMatrixd T(n, nq);
  T.setFromTriplets(t.begin(), t.end());
  const SparseMatrixd Tt = T.transpose();

  auto data = std::make_shared<FlexibleData>();
  FlexibleInvariants& I = data->inv;
  I.n = nq;
  I.mff = Tt * fe.M * T;
  I.K = Tt * fe.K * T;
  const Eigen::MatrixXd MR_t = fe.M * R_t, MR_w = fe.M * R_w;
  // m, Ū and the inertia tensor about frame_a's origin from the rigid-body modes
  I.m = R_t.col(0).dot(MR_t.col(0));
  if (!(I.m > 0.0))
    throw ParameterError(owner + ": mass.mtx gives a mass of " + exact_text(I.m) + " kg");
  {
    // a rigid translation carries the same mass along each axis, and no force across
    const Mat3d mt = R_t.transpose() * MR_t;
    const double off = (mt - I.m * Mat3d::Identity()).cwiseAbs().maxCoeff();
    if (off > 1e-10 * I.m)
      throw ParameterError(owner +
                           ": mass.mtx moves the mass of a rigid translation unevenly "
                           "(R_tᵀ·M·R_t = diag(" +
                           exact_text(mt(0, 0)) + ", " + exact_text(mt(1, 1)) + ", " +
                           exact_text(mt(2, 2)) + ") kg, off by " + exact_text(off) +
                           "): every node needs its translations in all three directions");
  }
  const Mat3d C = R_t.transpose() * MR_w;  // C_kj = e_k·(e_j × Ū) = ε_kjm·Ū_m
  for (int m = 0; m < 3; ++m) {
    double u = 0.0;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) u += 0.5 * levi_civita(k, j, m) * C(k, j);
    I.U(m) = u;
  }
  const Mat3d J = R_w.transpose() * MR_w;
  I.Ukl = 0.5 * J.trace() * Mat3d::Identity() - J;  // J = tr(Ū_kl)·I − Ū_kl, J_r = 0
  I.Sbar = (Tt * MR_t).transpose();
  const Eigen::MatrixXd W = (Tt * MR_w).transpose();  // rows: ∫ρ·(e_k × ū0)·S (+ rotary)
  // the antisymmetric part of ŪS_kl from W: B_ml = ½·Σ_n ε_mln·W_n
  std::array<Eigen::RowVectorXd, 9> B;
  for (int m = 0; m < 3; ++m)
    for (int l = 0; l < 3; ++l) {
      B[3 * m + l] = Eigen::RowVectorXd::Zero(nq);
      for (int k = 0; k < 3; ++k)
        if (levi_civita(m, l, k) != 0.0) B[3 * m + l] += 0.5 * levi_civita(m, l, k) * W.row(k);
    }

  // nodal data: each node's translational dofs
  std::map<int, std::array<int, 3>> trans;
  for (int i = 0; i < n; ++i) {
    const FeModel::Dof& d = fe.dofs[i];
    auto it = trans.emplace(d.node, std::array<int, 3>{-1, -1, -1}).first;
    if (d.direction <= 3) it->second[d.direction - 1] = i;
  }
  std::array<SparseMatrixd, 9> S_full;
  std::array<Eigen::RowVectorXd, 9> US_sym;
  if (!rotations) {
    // solid elements: M = m_ab ⊗ I₃, checked; then every invariant is exact
    for (const auto& [node, idx] : trans)
      for (int d = 0; d < 3; ++d)
        if (idx[d] < 0)
          throw ParameterError(owner + ": node " + std::to_string(node) + " has no dof " +
                               std::to_string(node) + "." + std::to_string(d + 1) +
                               ": a node of solid elements needs all three translations");
    auto diagonal = [&](int i) { return std::abs(fe.M.coeff(i, i)); };
    std::vector<std::vector<Eigen::Triplet<double>>> s(9);
    for (int c = 0; c < fe.M.outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(fe.M, c); it; ++it) {
        const FeModel::Dof &di = fe.dofs[it.row()], &dj = fe.dofs[c];
        const auto &a_idx = trans.at(di.node), &b_idx = trans.at(dj.node);
        // every stored entry against the x–x one, and each x–x one against y–y and z–z
        const double scale = 1e-10 * std::sqrt(diagonal(a_idx[0]) * diagonal(b_idx[0]));
        auto refuse = [&](int d, int e, double got, double expected) {
          throw ParameterError(
              owner + ": mass.mtx is not that of solid elements (one shape function per node for " +
              "x, y and z): M(" + std::to_string(di.node) + "." + std::to_string(d) + ", " +
              std::to_string(dj.node) + "." + std::to_string(e) + ") = " + exact_text(got) +
              " against " + exact_text(expected) + "; export without constraints or *TRANSFORM " +
              "(docs/fe-import.md)");
        };
        const double xx = fe.M.coeff(a_idx[0], b_idx[0]);
        const double expected = di.direction == dj.direction ? xx : 0.0;
        if (std::abs(it.value() - expected) > scale)
          refuse(di.direction, dj.direction, it.value(), expected);
        if (di.direction != 1 || dj.direction != 1) continue;
        for (int d = 1; d < 3; ++d) {
          const double same = fe.M.coeff(a_idx[d], b_idx[d]);
          if (std::abs(same - xx) > scale) refuse(d + 1, d + 1, same, xx);
        }
        // the scalar block m_ab at (a_k, b_l) for every pair of directions
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) s[3 * k + l].emplace_back(a_idx[k], b_idx[l], it.value());
      }
    for (int kl = 0; kl < 9; ++kl) {
      S_full[kl].resize(n, n);
      S_full[kl].setFromTriplets(s[kl].begin(), s[kl].end());
    }
    // ŪS_kl = ∫ρ·x_k·S_l = Σ_a x_a,k · (row of dof (a, l) of M)
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        for (const auto& [node, idx] : trans)
          if (idx[l] >= 0) d(idx[l]) = fe.nodes.at(node)(k);
        US_sym[3 * k + l] = (Tt * (fe.M * d)).transpose();
      }
  } else {
    // nodes with rotations: the second-order terms from lumped nodal masses (HRZ)
    double diagonal_sum = 0.0;
    for (const auto& [node, idx] : trans)
      for (int r : idx)
        if (r >= 0) diagonal_sum += fe.M.coeff(r, r);
    std::vector<std::vector<Eigen::Triplet<double>>> s(9);
    std::array<Eigen::VectorXd, 9> us;
    us.fill(Eigen::VectorXd::Zero(n));
    for (const auto& [node, idx] : trans) {
      double share = 0.0;
      for (int r : idx)
        if (r >= 0) share += fe.M.coeff(r, r);
      const double m_a = I.m * share / diagonal_sum;
      const Vec3d& x = fe.nodes.at(node);
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          if (idx[k] >= 0 && idx[l] >= 0) {
            s[3 * k + l].emplace_back(idx[k], idx[l], m_a);
            us[3 * k + l](idx[l]) = m_a * x(k);
          }
    }
    for (int kl = 0; kl < 9; ++kl) {
      S_full[kl].resize(n, n);
      S_full[kl].setFromTriplets(s[kl].begin(), s[kl].end());
      US_sym[kl] = (Tt * us[kl]).transpose();
    }
  }
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      // symmetric part from the nodal sums, antisymmetric from the rigid rotations (exact)
      I.US[3 * k + l] = 0.5 * (US_sym[3 * k + l] + US_sym[3 * l + k]) + B[3 * k + l];
      I.Skl[3 * k + l] = Tt * S_full[3 * k + l] * T;
    }
  I.Gr = Eigen::MatrixXd::Zero(3, nq);
  for (const double a : {damping.alpha1, damping.alpha2})
    if (!(a >= 0.0) || !std::isfinite(a))
      throw ParameterError(owner + ".damping: alpha1 and alpha2 must be finite and >= 0 (" +
                           exact_text(a) + ")");
  data->C = damping.alpha1 * I.mff + damping.alpha2 * I.K;
  data->p0_b = p_b;
  data->u_b = {ni, ni + 1, ni + 2};
  data->theta_b = {ni + 3, ni + 4, ni + 5};
  data->exact_torque_port = true;
  {
    // frame_b's six dofs must each move some node: one solid node, or nodes on a line, carry
    // no rotation about it
    const Eigen::MatrixXd Tb = Eigen::MatrixXd(T).rightCols(6);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> g(Tb.transpose() * Tb);
    if (!(g.eigenvalues()(0) > 1e-12 * g.eigenvalues()(5)))
      throw ParameterError(owner + ": frame_b's " + std::to_string(on_b.size()) +
                           " nodes do not fix all six of its dofs (a single node of solid " +
                           "elements, or nodes on one line, carry no rotation about it)");
    auto positive_definite = [](const SparseMatrixd& a) {
      Eigen::SimplicialLDLT<SparseMatrixd> ldlt(a);
      if (ldlt.info() != Eigen::Success) return false;
      const Eigen::VectorXd d = ldlt.vectorD();
      return d.minCoeff() > 1e-13 * d.cwiseAbs().maxCoeff();
    };
    if (!positive_definite(I.K))
      throw ParameterError(owner + ": the stiffness with frame_a's " + std::to_string(on_a.size()) +
                           " nodes clamped is not positive definite: does frame_a hold the body "
                           "(a face of a solid, not a single node), and has the mesh no "
                           "zero-energy modes?");
    if (!positive_definite(I.mff))
      throw ParameterError(owner +
                           ": the mass matrix with frame_a clamped is singular (reduced "
                           "integration of the mass, such as CalculiX's C3D20R, does that: use "
                           "C3D20)");
  }
  data->prepare(owner);
  return data;
}

std::string describe_fe_data(const FeModel& fe, const FlexibleData& data) {
  bool rotations = false;
  for (const FeModel::Dof& d : fe.dofs) rotations = rotations || d.direction > 3;
  std::ostringstream s;
  s << std::setprecision(12) << fe.nodes.size() << " nodes, " << fe.dofs.size() << " dofs ("
    << (rotations ? "with rotations: second-order inertia terms lumped"
                  : "translations only: every invariant exact")
    << "), frame_a " << std::set<int>(fe.frame_a.begin(), fe.frame_a.end()).size()
    << " nodes clamped, frame_b " << std::set<int>(fe.frame_b.begin(), fe.frame_b.end()).size()
    << " nodes rigid at (" << data.p0_b(0) << ", " << data.p0_b(1) << ", " << data.p0_b(2)
    << ") m; mass = " << data.inv.m << " kg, centre of mass at (" << data.inv.U(0) / data.inv.m
    << ", " << data.inv.U(1) / data.inv.m << ", " << data.inv.U(2) / data.inv.m << ") m";
  return s.str();
}

FeModel beam_fe_model(const BeamSpec& b) {
  const int nodes = b.nelm + 1, n = 6 * nodes;
  std::vector<Eigen::Triplet<double>> m, k;
  for (int j = 1; j <= b.nelm; ++j) {
    const BeamElementInvariants e = beam_element_invariants(b, j);
    const int first = 6 * (j - 1);
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 12; ++c) {
        if (e.mff(r, c) != 0.0) m.emplace_back(first + r, first + c, e.mff(r, c));
        if (e.K(r, c) != 0.0) k.emplace_back(first + r, first + c, e.K(r, c));
      }
  }
  FeModel fe;
  fe.M.resize(n, n);
  fe.K.resize(n, n);
  fe.M.setFromTriplets(m.begin(), m.end());
  fe.K.setFromTriplets(k.begin(), k.end());
  // symmetric to the last bit, as the files store one triangle
  fe.M = 0.5 * (fe.M + SparseMatrixd(fe.M.transpose()));
  fe.K = 0.5 * (fe.K + SparseMatrixd(fe.K.transpose()));
  for (int a = 1; a <= nodes; ++a) {
    fe.nodes[a] = Vec3d(b.L * (a - 1) / b.nelm, 0.0, 0.0);
    for (int d = 1; d <= 6; ++d) fe.dofs.push_back({a, d});
  }
  fe.frame_a = {1};
  fe.frame_b = {nodes};
  return fe;
}

struct FeBody::Built {
  FlexibleBody::Params body;
  std::vector<std::string> notes;
};

namespace {

FeBody::Built build_fe_body(const std::string& name, const FeModel& fe, const FeBody::Params& p) {
  FeBody::Built out;
  auto full = fe_body_data(fe, p.damping, name);
  out.notes.push_back(name + ": FE body, " + describe_fe_data(fe, *full));
  out.body.data = full;
  out.body.start = p.start;
  if (p.modes == 0 && p.f_max == 0.0) return out;
  const ModalBasis basis =
      craig_bampton_basis(*full, mode_selection(p.modes, p.f_max, p.mode_tol, name), name);
  out.notes.push_back(modal_note(name, basis));
  out.body.data = reduce_to_modes(*full, basis, name);
  return out;
}

}  // namespace

FeBody::FeBody(const std::string& name, const Params& p)
    : FeBody(name, build_fe_body(name, read_fe_model(p.folder, name), p)) {}

FeBody::FeBody(const std::string& name, const FeModel& fe, const Params& p)
    : FeBody(name, build_fe_body(name, fe, p)) {}

FeBody::FeBody(const std::string& name, Built built)
    : FlexibleBody(name, built.body), notes_(std::move(built.notes)) {}

void FeBody::describe(std::vector<std::string>& lines) const {
  lines.insert(lines.end(), notes_.begin(), notes_.end());
}

std::string FeBody::large_rotation_remedy(int needed) const {
  (void)needed;
  return "an FE body is linear in its frame_a: connect several bodies in a chain, or mesh the "
         "part as shorter bodies";
}

}  // namespace flexframe
