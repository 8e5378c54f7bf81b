// Substeps of the film solver: the stability limits that bound one (all measured on the current
// state), substeps that land exactly on a target time, and the stability guard's checks.
//
// Limits, each with its own reason:
//   advective   cfl_a dx_E / max|v|               E and L move at most cfl_a dx_E
//   capillary   cfl_c dx_E / sqrt(2 gamma_max / m_min)   explicit capillary waves (symplectic
//               Euler is stable while omega dt < 2; the curvature fit's stencil passes wave
//               numbers up to ~3/h, i.e. omega dt = 0.75 cfl_c at h = 4 dx_E; measured: stable
//               at cfl_c = 2, unstable at 3 on the 1200-E bubble)
//               (explicit capillary only; the implicit step has none)
//   accuracy    lambda / (N c)                    implicit capillary: waves of wavelength
//               >= capillaryWavelength get capillaryStepsPerPeriod substeps a period
//   definite    sqrt(margin / max(k1 Gamma* X))   eq. (9) stays definite (c0 < 0 everywhere);
//               the known stall of the Krylov solve is on indefinite systems (docs/film.md)
//   dilation    dilationLimit / max|div_s v|      eq. (3) keeps eta positive and smooth
//   maximum     FilmParams::maxStep (one frame at 30 fps)
#pragma once

#include <cstdint>
#include <string>

#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "film/film_params.h"

namespace rime::film {

struct StepLimits {
    double advective = 0, capillary = 0, accuracy = 0, definite = 0, dilation = 0, maximum = 0;
    double limit() const;
    // The smallest of the stability limits (all but accuracy and maximum): what the guard
    // holds a forced substep to.
    double stability() const;
    const char* binding() const;  // the name of the smallest
};

struct StepInputs {
    double spacing = 0;          // dx_E
    double maxSpeed = 0;         // max |v| over E and L
    double capillarySpeed = 0;   // max sqrt(2 gamma / m_n) over E
    double definitenessRate = 0;  // tangential.h's max k1 Gamma* X
    double maxDilation = 0;      // max |div_s v| over L
};

StepLimits stepLimits(const FilmParams& p, const StepInputs& in);

// The substep toward `remaining` seconds: remaining / ceil(remaining / limit), so that a run of
// equal substeps ends exactly on the target (frame) time.
double landingSubstep(double remaining, double limit);

// What the guard found: the first offending particle (lowest index) of a set, or ok.
struct GuardFinding {
    bool ok = true;
    int64_t index = -1;
    std::string quantity;  // "position", "velocity", "speed", "thickness", "E neighbours"
    double value = 0;
};

// The guard's particle check: finite positions and velocities, |v| <= maxSpeed, thickness
// finite and within [minThickness, maxThickness] (when `thickness` is given), and S_p > 0
// (when `weightSums` is given: an L particle without E neighbours would drop out of every
// transfer). In two halves, so that several checks share one wait: the scan leaves the first
// fault's code at *fault on the device (-1 for none) without waiting; describeFault turns a
// code read back into the finding (fetching the offending value).
void scanParticles(core::Device d, core::Span<const core::Vec3f> position, core::Span<const core::Vec3f> velocity,
                   core::Span<const float> thickness, core::Span<const float> weightSums, const FilmParams& p,
                   int64_t* fault);
GuardFinding describeFault(core::Device d, int64_t fault, core::Span<const core::Vec3f> position,
                           core::Span<const core::Vec3f> velocity, core::Span<const float> thickness,
                           core::Span<const float> weightSums);

}  // namespace rime::film
