// The material update of L, after the tangential solve: the thickness by eq. (3) of
// [Liu2025Supp] with MELP's relaxation toward E's thickness [Deng2022], and the temperature's
// relaxation to the ambient field (FilmParams). Volume and surfactant stay on L untouched.
#pragma once

#include <cstdint>

#include "core/device.h"
#include "core/vec.h"
#include "core/xpu.h"
#include "film/film_params.h"
#include "surface/neighborhood.h"
#include "surface/particle_set.h"

namespace rime::film {

// The ambient temperature at x: the reference temperature plus the linear gradient.
RIME_XPU_INLINE double ambientTemperature(const FilmParams& p, const core::Vec3f& x) {
    const core::Vec3f d = x - p.referencePoint;
    return p.ambientTemperature + dot(p.temperatureGradient, d);
}

// Initial L amounts from the film's thickness and concentration and each particle's area.
void initialiseL(core::Device d, surface::ParticleSet& l, FilmParams p, double eta, double conc);

// Eq. (3) on L, implicit in dt, then the thickness and temperature relaxations (the .cpp walks
// the formula). divE: eq. (12)'s div_s v on E, or null for the APIC estimate. max |div_s v|
// into *maxDilation, left on the device. ambientShift (on the device, or null): the ambient
// field is evaluated at x - *ambientShift (a free bubble carries its field along).
void updateThicknessAndTemperature(core::Device d, surface::ParticleSet& l,
                                   const surface::ParticleSet& e, const float* etaE,
                                   const float* divE, const surface::Neighborhood& lToE,
                                   FilmParams p, double dt, double* maxDilation,
                                   const core::Vec3f* ambientShift = nullptr);

// Gamma on L: surfactant / area, with L's area = volume / thickness.
void lConcentration(core::Device d, const surface::ParticleSet& l, float* out);

// L area = volume / thickness: the area its liquid covers (pscale for caches).
void lAreas(core::Device d, surface::ParticleSet& l);

}  // namespace rime::film
