// Explicit (forward Euler) stability limits of the grid discretisation. Forward Euler is
// stable while dt·|λ| ≤ 2 for every (real, negative) eigenvalue λ of the linearised right-
// hand side; the 5-point operator D∇² has |λ| ≤ 8D/h² (Gershgorin, also at a cold
// Dirichlet face), and a local rate r adds |λ| ≤ r. So dt ≤ 2 / (8D/h² + r).
#pragma once

#include "dendrite/params.h"

namespace rime::dendrite {

struct StabilityLimits {
    double phase = 0;        // ζ: anisotropic gradient energy plus the reaction
    double thermal = 0;      // T: diffusion plus Newton cooling
    double orientation = 0;  // θ_ori (infinite when it is not evolved); sub-cycled
    double limit() const;    // the substep's: the smaller of phase and thermal
};

// The largest |T| the model can reach, for the guard's bounds check (both solvers): the initial,
// boundary, ambient and melting temperatures plus the latent heat of freezing everything,
// twice over for overshoot.
double temperatureBound(const Physics& p, const Thermal& t);

// `evolveOrientation` false leaves the orientation limit infinite.
StabilityLimits stabilityLimits(const Physics& p, const Thermal& t, double dx,
                                bool evolveOrientation);

}  // namespace rime::dendrite
