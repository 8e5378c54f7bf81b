// Tangential dynamics on E, [Liu2025Supp, eqs. 1-3] with the EOS
// gamma = gamma0 - s Rbar T Gamma and T varying in space:
//   (9)  solve for Gamma (engine/film/surfactant_solve.h: the typo-fixed eq. (9), BiCGSTAB to
//        a stated tolerance), T, eta and Gamma* lagged;
//   (1)  u = u* - dt (2 Rbar s / (rho eta)) (T grad_s Gamma + Gamma* grad_s T) + (dt / rho) f;
//   (2), (3) hold for the Lagrangian amounts on L by construction (a material element keeps
//        its volume and surfactant; concentrations change with its area), see film_solver.h.
// Air drag is split off and integrated implicitly per point before the solve (its rate
// c_d / (rho eta) reaches 1e3/s on 20 nm films), so f in (1) and (9) is gravity alone.
#pragma once

#include "core/buffer.h"
#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "core/xpu.h"
#include "film/film_params.h"
#include "linalg/krylov.h"
#include "surface/open_edge.h"
#include "surface/operators.h"
#include "surface/pair_table.h"

namespace rime::film {

// The equation of state, N/m.
RIME_XPU_INLINE double surfaceTension(double gamma0, double sRbar, double T, double concentration) {
    return gamma0 - sRbar * T * concentration;
}

struct TangentialFields {
    core::Span<const float> gammaStar;       // Gamma*, mol/m^2
    core::Span<const float> thickness;       // eta*, m
    core::Span<const float> temperature;     // T*, K
    core::Span<const core::Vec3f> velocity;  // full E velocity v* (its tangential part is u*)
    // The normal velocity the surface moves with over the substep, whose dilation 2 H v_n eq. (2)
    // includes; empty: v* . n.
    core::Span<const float> normalMotion = {};
};

// Solves eq. (9) on E (self context `c`) and writes the new tangential velocity to `uOut`
// and Gamma to `gamma` (initial guess: Gamma*). Throws nothing on a stalled solve: the result
// says whether it met the tolerance (the caller's guard decides).
// expectedIterations: the last solve's count (KrylovOptions::expectedIterations), or 0.
// outcome: where to leave the solve's outcome on the device (KrylovOptions::outcomeOnDevice;
// the result returned is then pending), or null. pairs: c's pair table if the caller keeps one
// (SurfactantSystem), or null.
linalg::KrylovResult tangentialStep(core::Device d, const surface::OperatorContext& c,
                                    const TangentialFields& f, const FilmParams& p, double dt,
                                    core::Buffer<double>& gamma, core::Span<core::Vec3f> uOut,
                                    int expectedIterations = 0,
                                    linalg::KrylovOutcome* outcome = nullptr,
                                    const surface::PairTable* pairs = nullptr,
                                    const surface::WireImages* images = nullptr);

// max_i k1 Gamma*_i X_i with X = grad_s(1/eta) . grad_s T + lap_s T / eta, k1 = 2 Rbar s / rho:
// eq. (9)'s c0 = dt^2 (that) / Gamma* - 1/(dt Gamma*) stays negative (the system definite, see
// docs/design/film.md) while dt^2 times this is below 1. 0 when T is uniform. Left on the device at
// *out (no wait): the step limits read it with their other maxima.
void definitenessRateInto(core::Device d, const surface::OperatorContext& c,
                          const TangentialFields& f, const FilmParams& p, double* out);

}  // namespace rime::film
