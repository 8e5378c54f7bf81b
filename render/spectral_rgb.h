// Spectral → linear Rec.709 conversion: how a reflectance or radiance spectrum becomes the RGB
// the rest of the renderer (white lights, RGB textures, the Film) works in.
//
// Lights are "white" in Rec.709, i.e. D65. Colours must therefore be the spectrum integrated
// against CMF × D65 and normalised so that a perfect reflector gives Y = 1 and RGB (1, 1, 1).
// We have no CIE D65 table (and copy none), so the default replaces D65's spectral shape by a
// 6504 K blackbody (Planck, analytic) and then chromatically adapts (Bradford) from that
// blackbody's white to D65's white as the Rec.709 matrix defines it. White maps to (1, 1, 1)
// exactly; the residual error on soap-film colours against D65-table colours is measured in
// docs/rendering.md. Equal-energy E + Bradford and XYZ scaling are kept for that comparison.
//
// Two users: SpectralGrid (a fixed quadrature, 5 nm by default, for building RGB tables and
// reference colours) and SpectralToRgb (continuous weights for hero-wavelength path tracing).
#pragma once

#include <vector>

#include "core/xpu.h"
#include "render/colour.h"
#include "render/film.h"

namespace rime::render {

enum class IlluminantModel {
    Planck,       // blackbody at SpectralRgbOptions::temperature, then adapted to D65
    EqualEnergy,  // illuminant E (flat), then adapted to D65
};

enum class WhiteAdaptation {
    Bradford,    // von Kries in Bradford cone space (default)
    XyzScaling,  // independent X, Y, Z gains (what Cycles 4.2 does; kept for comparison)
};

struct SpectralRgbOptions {
    IlluminantModel illuminant = IlluminantModel::Planck;
    double temperature = 6504.0;  // K; D65's correlated colour temperature
    WhiteAdaptation adaptation = WhiteAdaptation::Bradford;
    double minWavelength = 380e-9;  // m; outside 380-780 nm the CMFs are < 0.2 % of their peak
    double maxWavelength = 780e-9;
};

// Relative spectral power of the source illuminant. The scale is arbitrary (it cancels in the
// Y = 1 normalisation); scale = 1 / planckRadiance(560 nm) keeps Planck values near 1.
RIME_XPU_INLINE double illuminantPower(IlluminantModel model, double temperature, double scale,
                                       double wavelength) {
    if (model == IlluminantModel::EqualEnergy) return 1.0;
    return planckRadiance(wavelength, temperature) * scale;
}

// Continuous conversion, a plain struct so it can be copied to a GPU. rgbDensity(λ) is the RGB
// contributed per metre of wavelength by a unit spectral value at λ:
//   RGB = ∫ L(λ) rgbDensity(λ) dλ  over [minWavelength, maxWavelength],
// with ∫ rgbDensity = (1, 1, 1).
struct SpectralToRgb {
    Matrix3 xyzToRgb;  // Rec.709 · adaptation / ∫ S ȳ dλ
    IlluminantModel illuminant = IlluminantModel::Planck;
    double temperature = 6504.0;
    double illuminantScale = 1.0;
    double minWavelength = 380e-9, maxWavelength = 780e-9;

    RIME_XPU_INLINE Rgb rgbDensity(double wavelength) const {
        const Vec3d cmf = cie1931Xyz(wavelength);
        const double s = illuminantPower(illuminant, temperature, illuminantScale, wavelength);
        const Vec3d v = xyzToRgb * Vec3d{s * cmf.x, s * cmf.y, s * cmf.z};
        return {v.x, v.y, v.z};
    }
};

// Validates (throws rime::InputError) and normalises by numerical integration (0.05 nm
// midpoint rule, far finer than the smooth integrand needs).
SpectralToRgb makeSpectralToRgb(const SpectralRgbOptions& options = {});

// Hero-wavelength sampling (Wilkie et al. 2014): one uniform u per path gives kCount wavelengths
// spread evenly (rotated by u) over the range; each has uniform pdf 1/(max - min). weight[i] is
// rgbDensity(λ_i) / (pdf · kCount), so the path's RGB estimate is Σ_i L(λ_i) · weight[i], an
// unbiased estimate of ∫ L rgbDensity dλ; a constant spectrum L = 1 gives (1, 1, 1) on average.
struct HeroWavelengths {
    static constexpr int kCount = 4;
    double wavelength[kCount];
    Rgb weight[kCount];
};

RIME_XPU_INLINE HeroWavelengths sampleHeroWavelengths(const SpectralToRgb& s, double u) {
    HeroWavelengths h;
    const double span = s.maxWavelength - s.minWavelength;
    const double scale = span / HeroWavelengths::kCount;  // 1 / (pdf · kCount)
    u = u - std::floor(u);                                // accept any u; [0, 1) expected
    for (int i = 0; i < HeroWavelengths::kCount; ++i) {
        double f = u + static_cast<double>(i) / HeroWavelengths::kCount;
        if (f >= 1) f -= 1;
        h.wavelength[i] = s.minWavelength + f * span;
        const Rgb d = s.rgbDensity(h.wavelength[i]);
        h.weight[i] = {d.r * scale, d.g * scale, d.b * scale};
    }
    return h;
}

// A fixed wavelength quadrature: RGB = Σ_i value(λ_i) · weight_i, normalised on the grid itself
// (render.md §1.2: Σ R S x̄ Δλ / Σ S ȳ Δλ) so that value ≡ 1 gives white (1, 1, 1) to rounding.
class SpectralGrid {
public:
    explicit SpectralGrid(const SpectralRgbOptions& options = {}, double step = 5e-9);

    int size() const { return static_cast<int>(mWavelengths.size()); }
    const std::vector<double>& wavelengths() const { return mWavelengths; }
    const std::vector<Rgb>& weights() const { return mWeights; }
    // The grid's image of a constant 1 spectrum (white, (1, 1, 1) up to rounding).
    Rgb white() const { return mWhite; }

    template <typename F>
    Rgb integrate(F&& value) const {
        Rgb sum;
        for (std::size_t i = 0; i < mWavelengths.size(); ++i) {
            const double v = value(mWavelengths[i]);
            sum.r += v * mWeights[i].r;
            sum.g += v * mWeights[i].g;
            sum.b += v * mWeights[i].b;
        }
        return sum;
    }

private:
    std::vector<double> mWavelengths;
    std::vector<Rgb> mWeights;
    Rgb mWhite;
};

}  // namespace rime::render
