#include "app/fe_cli.hpp"

#include <Eigen/SparseCholesky>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/cli_common.hpp"
#include "flexframe/components/fe_body.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe::cli {

namespace {

/// The frequencies and static tip displacement of one body's data.
void report(const std::string& what, const FlexibleData& d, int count,
            const Eigen::VectorXd& load) {
  const int n = d.inv.n;
  const int shown = std::min(count, n);
  const Eigen::VectorXd f = lowest_frequencies(d.inv.K, d.inv.mff, shown);
  std::cout << what << ", frame_b free: " << n << " coordinates\n";
  for (int k = 0; k < shown; ++k)
    std::cout << "  frequency[" << k + 1 << "] = " << std::setprecision(8) << f(k) << " Hz\n";
  if (load.size() == 0) return;
  // frame_b's load as generalised forces (Q_u = f, Q_θ = t at θ = 0)
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < 3; ++k) {
    q(d.u_b[k]) = load(k);
    q(d.theta_b[k]) = load(3 + k);
  }
  Eigen::SimplicialLDLT<SparseMatrixd> ldlt(d.inv.K);
  const Eigen::VectorXd u = ldlt.solve(q);
  for (int k = 0; k < 3; ++k)
    std::cout << "  u_b[" << k + 1 << "] = " << std::setprecision(10) << u(d.u_b[k]) << " m\n";
  for (int k = 0; k < 3; ++k)
    std::cout << "  theta_b[" << k + 1 << "] = " << std::setprecision(10) << u(d.theta_b[k])
              << " rad\n";
}

}  // namespace

int fe_info(const FeArgs& a) {
  if (!a.export_folder.empty()) {
    BeamSpec b;
    b.nelm = static_cast<int>(
        number_option("--nelm", a.beam_nelm, "must be a whole number >= 1", whole_count));
    write_fe_model(beam_fe_model(b), a.export_folder);
    std::cout << "wrote " << a.export_folder << ": the thesis beam (L 1 m, 50 mm square, nelm "
              << b.nelm << "), frame_a at node 1, frame_b at node " << b.nelm + 1 << "\n";
    return 0;
  }
  Eigen::VectorXd load;
  if (!a.load.empty()) {
    std::stringstream in(a.load);
    std::vector<double> v;
    for (std::string item; std::getline(in, item, ',');) {
      double x = 0.0;
      std::string why;
      if (!parse_number(item, x, why))
        throw ParameterError("--load '" + a.load + "': '" + item + "' " + why);
      v.push_back(x);
    }
    if (v.size() != 6)
      throw ParameterError("--load '" + a.load + "': expected fx,fy,fz,tx,ty,tz (6 numbers), got " +
                           std::to_string(v.size()));
    load = Eigen::Map<Eigen::VectorXd>(v.data(), 6);
  }
  if (a.frequencies < 1) throw ParameterError("--frequencies: must be >= 1");
  const FeModel fe = read_fe_model(a.folder, a.folder);
  const auto full = fe_body_data(fe, {}, a.folder);
  std::cout << a.folder << ": " << describe_fe_data(fe, *full) << "\n";
  const Mat3d J = full->inv.Ukl.trace() * Mat3d::Identity() - full->inv.Ukl + full->inv.Jr;
  std::cout << std::setprecision(8) << "  inertia about frame_a's origin [kg m2]: " << J(0, 0)
            << " " << J(1, 1) << " " << J(2, 2) << " (products " << J(0, 1) << " " << J(0, 2) << " "
            << J(1, 2) << ")\n";
  report("full body", *full, a.frequencies, load);
  if (a.modes.empty() && a.f_max.empty()) return 0;
  FeBody::Params p;
  if (a.modes == "auto") {
    p.modes = DynBeam::kAutoModes;
    if (!a.mode_tol.empty())
      p.mode_tol = number_option("--mode-tol", a.mode_tol, "must lie in (0, 1)", positive_finite);
  } else if (!a.modes.empty()) {
    p.modes = static_cast<int>(
        number_option("--modes", a.modes, "must be a whole number >= 1 or auto", whole_count));
  }
  if (!a.f_max.empty())
    p.f_max =
        number_option("--f-max", a.f_max, "must be a positive frequency [Hz]", positive_finite);
  FeBody body("body", fe, p);
  std::vector<std::string> notes;
  body.describe(notes);
  for (std::size_t k = 1; k < notes.size(); ++k) std::cout << notes[k] << "\n";
  report("modal body", body.data(), a.frequencies, load);
  return 0;
}

}  // namespace flexframe::cli
