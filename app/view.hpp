// app/view.hpp — `flexframe view`: a result file as a self-contained 3-D animation (one HTML
// page, three.js inlined at build time: viewer/, cmake/make-viewer-page.cmake) and as a VTK
// series (.pvd of .vtp) for ParaView. Beams are drawn from their node outputs (FlexibleBody's
// node[k].r_0, .u_0, .theta_0) through the Euler–Bernoulli shape functions, deformation magnified;
// bodies from cm.r_0; every distinct frame as a triad.
#pragma once

#include <string>
#include <vector>

#include "flexframe/core/math.hpp"

namespace flexframe::cli {

/// The options of `view`, as given.
struct ViewArgs {
  std::string results, out, vtk, scale, max_frames;
};

/// One node of a beam at one time, in world: position, displacement from its undeformed place
/// and small rotation (FlexibleBody's node outputs).
struct BeamNode {
  Vec3d r, u, theta;
};

/// A point of a beam's drawn centre line with its section's axes.
struct BeamSample {
  Vec3d p, ey, ez;
};

/// The centre line through `nodes` with `per_element` samples per element (and the last node),
/// deformation magnified by `scale`: between two nodes the axial displacement is linear, the
/// transverse one the cubic Hermite interpolation of the nodes' displacements and slopes
/// (θ × e), the torsion linear; the section's y axis is `y_axis` (the beam frame's, undeformed)
/// turned by the torsion and kept normal to the deformed tangent.
std::vector<BeamSample> beam_samples(const std::vector<BeamNode>& nodes, const Vec3d& y_axis,
                                     double scale, int per_element);

/// Writes the page (and the VTK series); returns the exit code.
int view(const ViewArgs& a);

}  // namespace flexframe::cli
