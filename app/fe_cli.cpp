#include "app/fe_cli.hpp"

#include <Eigen/SparseCholesky>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "app/cli_common.hpp"
#include "flexframe/components/fe_body.hpp"
#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe::cli {

namespace {

/// The most frequencies printed: each adds two vectors to the subspace iteration
/// (lowest_frequencies), whose cost grows with the square of their number.
constexpr int kMaxFrequencies = 100;
/// |load| [N, N·m]: the response is linear in the load, so a bound costs nothing; 1e15 N is
/// beyond any structure (the weight of 1e14 kg), and keeps K⁻¹·f finite for every stiffness the
/// matrix rules of read_fe_model allow.
constexpr double kMaxLoad = 1e15;

/// A whole-number option from `lo` to `hi`, checked on its value before it becomes an int:
/// "--nelm must be a whole number from 1 to 10000, got 3000000000".
int whole_option(const std::string& flag, const std::string& text, long long lo, long long hi) {
  const std::string rule =
      "a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
  double v = 0.0;
  std::string why;
  if (!parse_number(text, v, why))
    throw ParameterError(flag + " must be " + rule + ", got '" + printable(text) + "' (" + why +
                         ")");
  if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi) && v == std::floor(v)))
    throw ParameterError(flag + " must be " + rule + ", got " + printable(text));
  return static_cast<int>(v);
}

/// A number option that `ok` accepts, with its rule in the message.
double number(const std::string& flag, const std::string& text, const std::string& rule,
              bool (*ok)(double)) {
  double v = 0.0;
  std::string why;
  if (!parse_number(text, v, why))
    throw ParameterError(flag + " must be " + rule + ", got '" + printable(text) + "' (" + why +
                         ")");
  if (!ok(v)) throw ParameterError(flag + " must be " + rule + ", got " + printable(text));
  return v;
}

/// frame_b's load "fx,fy,fz,tx,ty,tz": six finite numbers within ±kMaxLoad.
Eigen::VectorXd parse_load(const std::string& text) {
  static const char* const names[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  const std::string given = "--load '" + printable(text) + "'";
  std::stringstream in(text);
  std::vector<double> v;
  for (std::string item; std::getline(in, item, ',');) {
    double x = 0.0;
    std::string why;
    if (!parse_number(item, x, why))
      throw ParameterError(given + ": '" + printable(item) + "' " + why);
    if (v.size() < 6 && !(std::abs(x) <= kMaxLoad))
      throw ParameterError(given + ": " + names[v.size()] + " must be a finite number from -1e15 " +
                           "to 1e15 [" + (v.size() < 3 ? "N" : "N·m") + "], got " +
                           printable(item));
    v.push_back(x);
  }
  if (text.empty() || text.back() == ',') v.push_back(NAN);  // getline drops a last empty item
  if (v.size() != 6)
    throw ParameterError(given + ": expected fx,fy,fz,tx,ty,tz (6 numbers), got " +
                         std::to_string(v.size()));
  return Eigen::Map<Eigen::VectorXd>(v.data(), 6);
}

/// The frequencies and static tip displacement of one body's data.
void report(const std::string& what, const FlexibleData& d, int count,
            const Eigen::VectorXd& load) {
  const int n = d.inv.n;
  const int shown = std::min(count, n);
  const Eigen::VectorXd f = lowest_frequencies(d.inv.K, d.inv.mff, shown);
  // the matrices' scale rule keeps these finite; a value that is not is refused, not printed
  for (int k = 0; k < shown; ++k)
    if (!std::isfinite(f(k)))
      throw ParameterError(what + ": frequency[" + std::to_string(k + 1) + "] came out " +
                           exact_text(f(k)) +
                           " Hz: the matrices' scales make the eigen-analysis meaningless");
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
  if (!u.allFinite())
    throw ParameterError(what + ": the static displacement under --load is not finite");
  for (int k = 0; k < 3; ++k)
    std::cout << "  u_b[" << k + 1 << "] = " << std::setprecision(10) << u(d.u_b[k]) << " m\n";
  for (int k = 0; k < 3; ++k)
    std::cout << "  theta_b[" << k + 1 << "] = " << std::setprecision(10) << u(d.theta_b[k])
              << " rad\n";
}

bool tolerance(double v) {
  return v > 0.0 && v < 1.0;
}

int export_beam(const FeArgs& a) {
  if (!a.folder.empty())
    throw ParameterError(
        "fe: give FOLDER or --export-beam DIR, not both (--export-beam writes "
        "the thesis beam's files and reads none)");
  for (const auto& [flag, value] : {std::pair{"--modes", &a.modes},
                                    {"--f-max", &a.f_max},
                                    {"--mode-tol", &a.mode_tol},
                                    {"--frequencies", &a.frequencies},
                                    {"--load", &a.load}})
    if (!value->empty())
      throw ParameterError(std::string(flag) +
                           " applies to reading a FOLDER; --export-beam only writes files");
  BeamSpec b;
  // BeamSpec's own range (components/beam/invariants.cpp)
  if (!a.beam_nelm.empty()) b.nelm = whole_option("--nelm", a.beam_nelm, 1, 10000);
  g_stage = "writing the thesis beam's FE files (nelm " + std::to_string(b.nelm) + ") to " +
            printable(a.export_folder);
  write_fe_model(beam_fe_model(b), a.export_folder);
  std::cout << "wrote " << printable(a.export_folder)
            << ": the thesis beam (L 1 m, 50 mm square, nelm " << b.nelm
            << "), frame_a at node 1, frame_b at node " << b.nelm + 1 << "\n";
  return 0;
}

}  // namespace

int fe_info(const FeArgs& a) {
  if (!a.export_folder.empty()) return export_beam(a);
  // every option against its rule, and against the others, before a file is read
  if (!a.beam_nelm.empty())
    throw ParameterError("--nelm applies only with --export-beam DIR (the beam's elements)");
  const Eigen::VectorXd load = a.load.empty() ? Eigen::VectorXd() : parse_load(a.load);
  const int frequencies =
      a.frequencies.empty() ? 6 : whole_option("--frequencies", a.frequencies, 1, kMaxFrequencies);
  FeBody::Params p;
  if (!a.modes.empty() && !a.f_max.empty())
    throw ParameterError(
        "--modes and --f-max: give one, not both (--modes n keeps the n "
        "lowest normal modes, --f-max F every one up to F Hz)");
  if (a.modes == "auto") {
    p.modes = DynBeam::kAutoModes;
  } else if (!a.modes.empty()) {
    // bounded by the body's coordinates once they are known (below); an int before
    double v = 0.0;
    std::string why;
    if (!parse_number(a.modes, v, why) || !(v >= 1.0 && v <= std::numeric_limits<int>::max()) ||
        v != std::floor(v))
      throw ParameterError(
          "--modes must be auto or a whole number from 1 to the body's "
          "coordinates less frame_b's six, got " +
          printable(a.modes));
    p.modes = static_cast<int>(v);
  }
  // refused, not ignored: a tolerance that is not applied would read as a converged choice
  if (!a.mode_tol.empty() && a.modes != "auto")
    throw ParameterError("--mode-tol applies only with --modes auto (the target of its choice), " +
                         (a.modes.empty() ? std::string("and no --modes is given")
                                          : "got --modes " + printable(a.modes)));
  if (!a.mode_tol.empty())
    p.mode_tol =
        number("--mode-tol", a.mode_tol, "a number between 0 and 1 (exclusive)", tolerance);
  if (!a.f_max.empty())
    p.f_max = number("--f-max", a.f_max, "a positive finite frequency [Hz]", positive_finite);

  const std::string folder = printable(a.folder);
  g_stage = "reading the FE folder " + folder;
  const FeModel fe = read_fe_model(a.folder, "fe");  // its messages name each file
  g_stage = "building the FE body of " + folder + " (" + std::to_string(fe.dofs.size()) + " dofs)";
  const auto full = fe_body_data(fe, {}, folder);
  std::cout << folder << ": " << describe_fe_data(fe, *full) << "\n";
  const Mat3d J = full->inv.Ukl.trace() * Mat3d::Identity() - full->inv.Ukl + full->inv.Jr;
  std::cout << std::setprecision(8) << "  inertia about frame_a's origin [kg m2]: " << J(0, 0)
            << " " << J(1, 1) << " " << J(2, 2) << " (products " << J(0, 1) << " " << J(0, 2) << " "
            << J(1, 2) << ")\n";
  g_stage = "computing the frequencies of " + folder + " (" + std::to_string(full->inv.n) +
            " coordinates)";
  report("full body", *full, frequencies, load);
  if (a.modes.empty() && a.f_max.empty()) return 0;
  const int most = full->inv.n - 6;
  if (most >= 1 && p.modes > most)
    throw ParameterError("--modes must be auto or a whole number from 1 to " +
                         std::to_string(most) + " (the body's " + std::to_string(full->inv.n) +
                         " coordinates less frame_b's six), got " + printable(a.modes));
  g_stage = "reducing the FE body of " + folder + " to modes (a dense eigenproblem of its " +
            std::to_string(most) + " interior coordinates)";
  FeBody body("body", fe, p);
  std::vector<std::string> notes;
  body.describe(notes);
  for (std::size_t k = 1; k < notes.size(); ++k) std::cout << notes[k] << "\n";
  report("modal body", body.data(), frequencies, load);
  return 0;
}

}  // namespace flexframe::cli
