// examples/double_pendulum.cpp — a flexible double pendulum, written as a user of the installed
// package writes it: a rigid first link and, hinged to its end, a flexible second link (a DynBeam)
// with a small body at its tip, released horizontal at rest under gravity.
//
// It prints the hinge angles and the beam's tip deflection as it swings, writes the angles and the
// tip's path to double_pendulum.csv (write_results: .mat would give a Dymola result), and checks
// the energy balance the way one checks a model of one's own: with no damping and no drives,
// kinetic, gravitational and elastic energy must add up to a constant. Exit status 1 if not.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <flexframe/flexframe.hpp>

using namespace flexframe;

int main() {
  Model m;
  auto& world = m.add<World>("world");  // gravity (0, −9.81, 0) m/s²

  auto& shoulder = m.add<Revolute>("shoulder", Revolute::Params{});  // about z, free
  BodyShape::Params link;
  link.r_AB = Vec3d(0.5, 0, 0);  // 0.5 m along x: the pendulum starts horizontal [m]
  link.mass.m = 1.0;             // [kg]
  link.mass.r_CM = Vec3d(0.25, 0, 0);
  link.mass.I = Vec3d(1e-4, 2e-2, 2e-2).asDiagonal();  // [kg·m²] about the centre of mass
  auto& upper = m.add<BodyShape>("upper", link);

  auto& elbow = m.add<Revolute>("elbow", Revolute::Params{});
  DynBeam::Params beam;  // along its frame_a's x axis
  beam.beam.L = 0.5;     // [m]
  beam.beam.nelm = 4;
  beam.beam.E = 7e9;  // a soft aluminium-like strip, so that it bends visibly [Pa]
  beam.beam.G = 2.6e9;
  beam.beam.rho = 2700;                                      // [kg/m³]
  beam.beam.section = CrossSection::rectangle(0.02, 0.005);  // 20 mm wide, 5 mm thick [m]
  // undamped, so that its highest modes would set the step size: keep frame_b's six static
  // modes and the four lowest normal modes (Craig–Bampton), which is what a swing excites
  beam.modes = 4;
  auto& lower = m.add<DynBeam>("lower", beam);
  RigidBody::Params tip;
  tip.mass.m = 0.1;  // [kg]
  tip.mass.I = Mat3d::Zero();
  auto& weight = m.add<RigidBody>("tip", tip);

  m.connect(world.frame_b, shoulder.frame_a);
  m.connect(shoulder.frame_b, upper.frame_a);
  m.connect(upper.frame_b, elbow.frame_a);
  m.connect(elbow.frame_b, lower.frame_a);
  m.connect(lower.frame_b, weight.frame_a);

  const Dae dae = assemble(m, "double_pendulum");
  SolverOptions o;
  o.t_end = 0.5;
  o.dt_out = 0.01;
  o.rtol = 1e-9;
  o.atol = 1e-11;

  const char* energies[] = {"upper.E_kin", "upper.E_pot", "tip.E_kin", "tip.E_pot",
                            "lower.E_kin", "lower.E_pot", "lower.E_el"};
  const int phi1 = dae.find("shoulder.phi"), phi2 = dae.find("elbow.phi");
  const int bend = dae.find("lower.u_b[2]");  // tip deflection in the beam's frame_a [m]
  // the results a plot needs, in the same selection --vars makes on the command line
  const auto results = write_results(dae, "double_pendulum.csv",
                                     {"shoulder.phi", "elbow.phi", "lower.frame_b.r_0[*]"});
  double e0 = NAN, drift = 0.0, kinetic = 0.0;
  std::printf("%6s %12s %12s %14s\n", "t [s]", "shoulder.phi", "elbow.phi", "lower.u_b[2]");
  const SolverStats stats = simulate(dae, o, [&](double t, const double* y, const double*) {
    results->row(t, y);
    double e = 0.0;
    for (const char* name : energies) e += y[dae.find(name)];
    if (std::isnan(e0)) e0 = e;
    drift = std::max(drift, std::abs(e - e0));
    kinetic = std::max(kinetic, y[dae.find("upper.E_kin")] + y[dae.find("lower.E_kin")]);
    if (std::fmod(t + 1e-9, 0.05) < 2e-9)
      std::printf("%6.2f %12.6f %12.6f %14.3e\n", t, y[phi1], y[phi2], y[bend]);
  });
  results->commit();  // double_pendulum.incomplete.csv becomes double_pendulum.csv
  std::printf("%s\nwrote %s (%d rows)\n", stats.to_text().c_str(), results->path().c_str(),
              results->rows());
  // the balance holds to the integration tolerance: rtol 1e-9 keeps the drift some orders of
  // magnitude under 1e-6 of the energy that changes form
  std::printf("energy drift %.3g J of %.3g J kinetic\n", drift, kinetic);
  return drift < 1e-6 * kinetic ? 0 : 1;
}
