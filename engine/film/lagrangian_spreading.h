// L spreads toward uniform coverage. L moves with the flow and is never reseeded, so where the
// flow converges (on a wire that holds a draining film) L bunches, and beside the bunch it
// thins out until an E point has no L within its support and its thickness would be zero.
// Particle shifting [Lind2012] cures the same clustering in SPH: each L particle moves a little
// down the gradient of L's coverage
//   c(x) = sum_l A_l W-bar(|T(x - x_l)|),   A_l = volume_l / thickness_l,
// (1 where L covers the film once), by delta = -D dt T(grad c) / c, capped at cap dx_E. D is a
// diffusivity (m^2/s), so the spreading per second does not depend on the substep. L carries
// its volume, surfactant, thickness and temperature: nothing is created or lost, the material
// only moves where it was thin on particles. Where L covers the film uniformly, nothing moves.
#pragma once

#include "core/device.h"
#include "core/span.h"
#include "surface/neighborhood.h"
#include "surface/open_edge.h"
#include "surface/particle_set.h"

namespace rime::film {

// c at E (eToL: E's L neighbours), its eq. (12) gradient on E (eSelf), Shepard-averaged to L
// (lToE), then L's shift, applied to L's positions; pinned L (may be empty) stay, and so do the
// L within h of an open film's wire, where the coverage is one-sided and its gradient would
// push them onto the wire. scratch: an E-sized work buffer.
void spreadLagrangian(core::Device d, const surface::ParticleSet& e,
                      const surface::Neighborhood& eSelf, const surface::Neighborhood& eToL,
                      const surface::Neighborhood& lToE, surface::ParticleSet& l,
                      core::Span<const uint8_t> lPinned, const surface::OpenEdge& edge,
                      double diffusivity, double dt, double cap, double spacingE,
                      core::Span<float> scratch);

}  // namespace rime::film
