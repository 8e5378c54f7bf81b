// E stays quasi-uniform ("Eulerian" within the surface): each E point moves tangentially down
// the gradient of the 2-D number density n_i = sum_j W-bar(|T_i(x_i - x_j)|), then back onto
// the surface that E defined before the move. MELP [Deng2022] (Even_Out_E) equalises the same
// density by a Jacobi solve with the same per-step cap (0.2 dx_E); one explicit relaxation sweep
// per call is enough here because it runs every substep.
//
// The shift is delta_i = -strength * dx_E * h * T_i(grad n_i) / n_i, capped at cap * dx_E, and
// the moved point is put on the quadric fitted to E around x_i: x_i + u t1 + v t2 +
// (w(u, v) - w(0, 0)) n. Only the fit's change from x_i is used, so its constant bias (the
// quadric is not a sphere) never moves a point normally: the enclosed volume stays put.
// E carries only its normal velocity from step to step (everything else is splatted from L),
// so a tangential shift moves no material and changes no conserved amount.
#pragma once

#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "surface/neighborhood.h"
#include "surface/open_edge.h"

namespace rime::film {

// Writes the redistributed positions of E (positions/normals, self neighbourhood `self`) to
// `out` (may not alias `positions`). Points with frozen[i] != 0 stay (pinned boundary points,
// and those near a sharp corner of the wire); `frozen` may be empty. With an open film's `edge`,
// the images across the wire of the points near it enter the density (surface/open_edge.h), so
// a point near the wire sees a two-sided density rather than being drawn onto and across the
// wire. The caller rebuilds geometry after.
void redistributeSurfacePoints(core::Device d, core::Span<const core::Vec3f> positions,
                               core::Span<const core::Vec3f> normals,
                               const surface::Neighborhood& self, float spacing, float strength,
                               float cap, core::Span<const uint8_t> frozen,
                               const surface::OpenEdge& edge, core::Span<core::Vec3f> out);

}  // namespace rime::film
