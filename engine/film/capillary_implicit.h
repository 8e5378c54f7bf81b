// The capillary force implicit in the normal displacement, so that a substep is not bound by
// the fastest capillary wave the E spacing resolves (the explicit limit dx_E / sqrt(2 gamma/m)
// takes 71 substeps a frame at 120k E). Linearised about the current surface, the force
// -4 gamma H(x + delta n) = -4 gamma H(x) - 4 gamma J delta, with J = dH/d(delta) the height
// fit's own curvature Jacobian (geometry.h's curvatureJacobian), so the implicit stiffness is
// the explicit force's, wave number by wave number. The step, per unit area,
//   m (v' - v) = dt f(x) - 4 gamma beta dt^2 J (v + v')     x' = x + dt (v + v') / 2
// is the trapezoidal rule at beta = 1/4, energy-conserving when J is the true stiffness. J
// underestimates it by about 9 %, which alone would grow the waves the step does not resolve;
// correctCapillary's Newton step with the curvature fitted at the predicted surface makes the
// step the trapezoidal rule with the true force, stable and undamped on the resolved waves
// (docs/design/film.md).
// Rows of pinned points are v' = 0. The system (I + c J) v' = v* - c J v, c = 4 beta gamma
// dt^2 / m, is solved with BiCGSTAB to FilmParams::capillaryTolerance.
#pragma once

#include "core/buffer.h"
#include "core/device.h"
#include "core/span.h"
#include "film/film_params.h"
#include "linalg/krylov.h"
#include "surface/neighborhood.h"
#include "film/normal_forces.h"

namespace rime::film {

// vn holds v* = v + dt f(x) / m (normalForces' output) on entry and v' on exit; vStart is the
// normal velocity v at the start of the substep; jacobian is per pair of `self`. `pinned` may
// be empty. outcome: as tangentialStep's (the solve's outcome left on the device), or null.
linalg::KrylovResult implicitCapillary(core::Device d, const NormalFields& f,
                                       const surface::Neighborhood& self,
                                       core::Span<const float> jacobian,
                                       core::Span<const float> invMass,
                                       core::Span<const uint8_t> pinned, const FilmParams& p,
                                       double dt, core::Span<const float> vStart,
                                       core::Span<float> vn, int expectedIterations = 0,
                                       linalg::KrylovOutcome* outcome = nullptr);

// The corrector of the trapezoidal rule: with v'_0 in vn (implicitCapillary's output) and v* in
// vStar, the surface is moved to x'_0 = x + dt (v + v'_0) / 2 n, its mean curvature H(x'_0) is
// fitted there on the same neighbour lists (surface/geometry.h), and one Newton step of
//   v' = v* - (2 gamma dt / m) (H(x') - H(x))
// is taken with I + cJ as the Jacobian: (I + cJ) v'_1 = v* - (2 gamma dt / m) (H(x'_0) - H(x))
// + cJ v'_0. The fixed point is the trapezoidal rule with the true force at both ends, so the
// step neither damps nor excites a resolved wave whatever J's error (docs/design/film.md, *The
// implicit capillary step*). scratchP, scratchN and scratchH are E-sized work buffers.
linalg::KrylovResult correctCapillary(core::Device d, const NormalFields& f,
                                      const surface::Neighborhood& self,
                                      core::Span<const float> jacobian,
                                      core::Span<const float> invMass,
                                      core::Span<const uint8_t> pinned, const FilmParams& p,
                                      double dt, core::Span<const float> vStart,
                                      core::Span<const float> vStar, core::Span<float> vn,
                                      core::Span<core::Vec3f> scratchP,
                                      core::Span<core::Vec3f> scratchN, core::Span<float> scratchH,
                                      core::Span<float> scratchV, int expectedIterations = 0,
                                      linalg::KrylovOutcome* outcome = nullptr);

// (vStart + vn) / 2 into out: the normal velocity that moves the surface over the substep.
void midpointVelocity(core::Device d, core::Span<const float> vStart, core::Span<const float> vn,
                      core::Span<float> out);

}  // namespace rime::film
