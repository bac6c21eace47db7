#include "models/thesis_report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "flexframe/core/assembler.hpp"
#include "flexframe/core/results.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "models/registry.hpp"
#include "models/thesis_reference.hpp"

namespace flexframe {

namespace {

/// One model run, with the named outputs kept in memory.
struct Run {
  std::vector<double> t;
  std::vector<std::vector<double>> values;  // [output][time]
  std::vector<std::string> names;
  double at(const std::string& name, double time) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name)
        for (std::size_t k = 0; k < t.size(); ++k)
          if (std::abs(t[k] - time) < 1e-9) return values[i][k];
    throw std::runtime_error("thesis report: no output " + name +
                             " at t = " + std::to_string(time));
  }
  const std::vector<double>& series(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return values[i];
    throw std::runtime_error("thesis report: no output " + name);
  }
};

Run run(const std::string& model, const std::vector<std::string>& keep, const std::string& dir) {
  const ModelSpec& spec = find_model(model);
  auto m = build_model(spec, resolve_params(spec, {}));
  Dae dae = assemble(*m, spec.name);
  Run r;
  r.names = keep;
  r.values.resize(keep.size());
  std::vector<int> index;
  for (const auto& k : keep) index.push_back(dae.find(k));  // throws for a wrong name
  std::unique_ptr<CsvWriter> csv;
  if (!dir.empty())
    csv = std::make_unique<CsvWriter>(dir + "/" + model + ".csv", dae.output_names(),
                                      dae.output_variables());
  simulate(dae, spec.defaults, [&](double t, const double* y, const double*) {
    r.t.push_back(t);
    for (std::size_t i = 0; i < index.size(); ++i) r.values[i].push_back(y[index[i]]);
    if (csv) csv->row(t, y);
  });
  if (csv) csv->commit();
  return r;
}

/// Mean of the last `count` local maxima of x (parabola through each sampled maximum).
double mean_last_maxima(const std::vector<double>& x, int count) {
  std::vector<double> maxima;
  for (std::size_t k = 1; k + 1 < x.size(); ++k)
    if (x[k] > x[k - 1] && x[k] >= x[k + 1]) {
      const double a = x[k - 1], b = x[k], c = x[k + 1], d = a - 2 * b + c;
      maxima.push_back(d < 0 ? b - 0.125 * (a - c) * (a - c) / d : b);
    }
  if (static_cast<int>(maxima.size()) < count) return NAN;
  double s = 0.0;
  for (int i = 0; i < count; ++i) s += maxima[maxima.size() - 1 - i];
  return s / count;
}

std::string pct(double ours, double theirs) {
  if (!std::isfinite(theirs) || theirs == 0.0) return "";
  std::ostringstream s;
  s << std::showpos << std::fixed << std::setprecision(2) << 100.0 * (ours - theirs) / theirs
    << " %";
  return s.str();
}

}  // namespace

ThesisReport run_thesis(const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);
  ThesisReport rep;
  const char* axes[3] = {"x", "y", "z"};
  const std::vector<std::string> local = {"beam.u_b[1]",     "beam.u_b[2]",     "beam.u_b[3]",
                                          "beam.theta_b[1]", "beam.theta_b[2]", "beam.theta_b[3]"};
  // beam of the thesis: L = 1 m, 50 mm square, E = 70 GPa, G = 26 GPa, ρ = 2700 kg/m³
  const double L = 1.0, A = 0.0025, I = 0.05 * 0.05 * 0.05 * 0.05 / 12.0,
               Kv = 0.422 * std::pow(0.05, 4) / 3.0, E = 70e9, G = 26e9, q = 2700 * A * 9.81;
  const double P = 1000.0, M = 1000.0;

  const double t1 = thesis::kFirstAmplitudeTime;
  {  // table 4
    const Run r = run("ForceXZTorqueXZ", local, out_dir);
    const double closed[6] = {
        P * L / E / A,    M * L * L / (2 * E * I),  P * L * L * L / (3 * E * I),
        M * L / (G * Kv), -P * L * L / (2 * E * I), M * L / (E * I)};
    for (int i = 0; i < 6; ++i) {
      const bool tr = i < 3;
      const auto& first = tr ? thesis::kTable4FirstTranslation : thesis::kTable4FirstRotation;
      const auto& steady = tr ? thesis::kTable4SteadyTranslation : thesis::kTable4SteadyRotation;
      const std::string what = std::string(tr ? "translation " : "rotation ") + axes[i % 3];
      rep.rows.push_back({"4 first amplitude", what, first.dymola[i % 3], first.abaqus[i % 3],
                          r.at(local[i], t1), 0.0});
      rep.rows.push_back({"4 steady state", what, steady.dymola[i % 3], steady.abaqus[i % 3],
                          r.at(local[i], 1.0), closed[i]});
    }
  }
  {  // table 5: y and z
    const Run r = run("ForceYGTorqueY", local, out_dir);
    const double closed[6] = {0.0,
                              P * L * L * L / (3 * E * I) - q * std::pow(L, 4) / (8 * E * I),
                              -M * L * L / (2 * E * I),
                              0.0,
                              M * L / (E * I),
                              P * L * L / (2 * E * I) - q * L * L * L / (6 * E * I)};
    for (int i : {1, 2, 4, 5}) {
      const bool tr = i < 3;
      const auto& first = tr ? thesis::kTable5FirstTranslation : thesis::kTable5FirstRotation;
      const auto& steady = tr ? thesis::kTable5SteadyTranslation : thesis::kTable5SteadyRotation;
      const std::string what = std::string(tr ? "translation " : "rotation ") + axes[i % 3];
      rep.rows.push_back({"5 first amplitude", what, first.dymola[i % 3], first.abaqus[i % 3],
                          r.at(local[i], t1), 0.0});
      rep.rows.push_back({"5 steady state", what, steady.dymola[i % 3], steady.abaqus[i % 3],
                          r.at(local[i], 1.0), closed[i]});
    }
  }
  for (int i = 0; i < 3; ++i) {  // table 6
    const std::string model = std::string("Translation") + (i == 0 ? "X" : i == 1 ? "Y" : "Z");
    const std::string u = "beam.u_b[" + std::to_string(i + 1) + "]";
    const Run r = run(model, {u}, out_dir);
    rep.rows.push_back({"6 mean of 8 last maxima", model + " translation " + axes[i],
                        thesis::kTable6.dymola[i], thesis::kTable6.abaqus[i],
                        mean_last_maxima(r.series(u), 8), 0.0});
  }
  for (const char* model : {"ReactionForces", "ReactionTorques"}) {  // figures 18, 19
    const bool forces = std::string(model) == "ReactionForces";
    std::vector<std::string> keep;
    for (int i = 1; i <= 3; ++i)
      keep.push_back(std::string("beam.frame_a.") + (forces ? "f[" : "t[") + std::to_string(i) +
                     "]");
    const Run r = run(model, keep, out_dir);
    for (int i = 0; i < 3; ++i) {
      // the support's action on the beam, in frame_a (= world): the load, reversed; for the
      // torques the forces' lever arm adds nothing (ReactionTorques has no force)
      rep.rows.push_back({std::string("reaction steady state"),
                          std::string(model) + " " + (forces ? "f " : "t ") + axes[i], NAN, NAN,
                          r.at(keep[i], 1.0), -1000.0});
    }
  }
  // group the rows by table, in the order the tables were first met
  std::vector<std::string> order;
  for (const ThesisRow& r : rep.rows)
    if (std::find(order.begin(), order.end(), r.table) == order.end()) order.push_back(r.table);
  std::stable_sort(rep.rows.begin(), rep.rows.end(), [&](const ThesisRow& a, const ThesisRow& b) {
    return std::find(order.begin(), order.end(), a.table) <
           std::find(order.begin(), order.end(), b.table);
  });
  rep.notes = {
      "first amplitude: the value at t = 0.012 s (the thesis's time of the first maximum);",
      "damping: the thesis states none. One Rayleigh setting, zeta = 0.11771 at 41.13 Hz and "
      "712.8 Hz (first bending and torsion modes), was calibrated on ForceXZTorqueXZ's "
      "u_y(0.012 s) = 21.8086e-3 m (Dymola) and is used unchanged in every model, so the other "
      "first amplitudes are predictions; they depend on the damping model, which is why they "
      "differ from Dymola and Abaqus by up to a few per cent while the steady states agree;",
      "steady state: the value at t = 1 s against the linear static solution (closed form; loads "
      "resolved in world act on the tip in frame_a's directions, as in the thesis (42));",
      "table 6: mean of the eight last local maxima over 0..1 s of the local displacement along "
      "the direction of the prescribed motion 0.1·sin(2π·10·t) m;",
      "reactions: the cut force and torque on the beam at frame_a at t = 1 s (the thesis shows "
      "figures only; its reaction torques had the wrong sign)."};
  rep.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rep;
}

std::string ThesisReport::to_text() const {
  std::ostringstream s;
  std::string table;
  auto num = [](double v) {
    std::ostringstream n;
    if (std::isfinite(v))
      n << std::scientific << std::setprecision(5) << v;
    else
      n << "-";
    return n.str();
  };
  for (const ThesisRow& r : rows) {
    if (r.table != table) {
      table = r.table;
      s << "\nTable " << table << "\n"
        << std::left << std::setw(34) << "quantity" << std::setw(14) << "Dymola" << std::setw(14)
        << "Abaqus" << std::setw(14) << "flexframe" << std::setw(12) << "vs Dymola" << std::setw(12)
        << "vs Abaqus" << std::setw(14) << "closed form"
        << "vs closed\n";
    }
    s << std::left << std::setw(34) << r.quantity << std::setw(14) << num(r.dymola) << std::setw(14)
      << num(r.abaqus) << std::setw(14) << num(r.flexframe) << std::setw(12)
      << pct(r.flexframe, r.dymola) << std::setw(12) << pct(r.flexframe, r.abaqus) << std::setw(14)
      << (r.closed_form != 0.0 ? num(r.closed_form) : "") << pct(r.flexframe, r.closed_form)
      << "\n";
  }
  s << "\nNotes:\n";
  for (const auto& n : notes) s << "  - " << n << "\n";
  s << "wall time " << std::fixed << std::setprecision(2) << wall_seconds << " s\n";
  return s.str();
}

}  // namespace flexframe
