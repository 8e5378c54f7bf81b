// Soap films in the spectral mode: the path carries hero wavelengths (render/spectral_rgb.h,
// one uniform number per path) and, per wavelength, the product of the films' Airy R or T it
// has met. Everything else in the scene stays RGB, so the path's RGB contribution is
//   (Σ_i factor_i · weight_i) ⊙ (RGB throughput · RGB radiance),
// whose expectation over the wavelengths is ∫ factor(λ) rgbDensity(λ) dλ ⊙ (…): the exact
// spectral film colour under white light (the CIE D65 and CMF tables, render/spectral_rgb.h),
// and exactly the RGB value when no film was met.
// Until a path meets a spectral film the weight is (1, 1, 1) exactly, so spectral films add no
// colour noise to paths that never see them.
#pragma once

#include "render/bsdf.h"
#include "render/spectral_rgb.h"

namespace rime::render {

struct HeroFilmState {
    HeroWavelengths hero{};
    double factor[HeroWavelengths::kCount] = {1, 1, 1, 1};
    bool active = false;  // a spectral film was met

    // Σ_i factor_i · weight_i, or (1, 1, 1) before any spectral film.
    Spectrum rgbWeight() const;
    // Same with an extra per-wavelength factor (a shadow ray's film transmittance).
    Spectrum rgbWeight(const double extra[HeroWavelengths::kCount]) const;
};

// Unpolarised Airy reflectance and transmittance of film material m (thickness in m) at the
// path's wavelengths, incidence cosine cosTheta (sign ignored).
void heroFilmResponse(const Material& m, double thickness, double cosTheta,
                      const HeroWavelengths& hero, double r[HeroWavelengths::kCount],
                      double t[HeroWavelengths::kCount]);

// The spectral twin of the RGB film lobe choice: reflect with probability ΣR / (ΣR + ΣT) over
// the wavelengths, multiply the state's factors by R_i / P or T_i / (1 − P). `out` gets the
// direction, the lobe probability and an RGB weight of 1 (the colour lives in the state).
bool sampleSoapFilmHero(const Material& m, double thickness, const Vec3d& wo, const Vec3d& n,
                        double uLobe, HeroFilmState& state, BsdfSample& out);

}  // namespace rime::render
