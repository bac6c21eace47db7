// flexframe/components/beam/cross_section.hpp — section constants of a prismatic beam (thesis table
// 2).
//
// The beam axis is x; h is the section's extent along y, w along z. I_y = ∫z² dA resists bending
// about y (deflection along z), I_z = ∫y² dA bending about z (deflection along y), K_v is St
// Venant's torsion constant (G·K_v is the torsional stiffness).
#pragma once

#include <string>

namespace flexframe {

struct CrossSection {
  double A = 0.0;    ///< area [m²]
  double I_y = 0.0;  ///< second moment about y [m⁴]
  double I_z = 0.0;  ///< second moment about z [m⁴]
  double K_v = 0.0;  ///< St Venant torsion constant [m⁴]
  std::string description;

  /// h along y, w along z [m]; K_v = a·b³/3·F(a/b) with a >= b and F from table 3, interpolated.
  static CrossSection rectangle(double h, double w);
  /// square pipe of outer width w_o and wall thickness t, inner width w_o − t (thesis (49)) [m]
  static CrossSection square_pipe(double w_o, double t);
  /// solid circle of diameter d [m]
  static CrossSection circle(double d);
  /// tube of outer diameter d_o and thickness t, inner diameter d_o − t (thesis (49)) [m]
  static CrossSection tube(double d_o, double t);
  /// any section given by its constants
  static CrossSection general(double A, double I_y, double I_z, double K_v);
};

/// F(a/b) of thesis table 3 (a/b >= 1), linear between its entries, towards 1 as b/a -> 0.
double st_venant_factor(double aspect);

}  // namespace flexframe
