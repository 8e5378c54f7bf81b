// Colour science for the renderer: CIE 1931 2° colour matching functions (analytic fit),
// XYZ ↔ linear Rec.709, luminance, chromatic adaptation, blackbody spectra and the sRGB
// encoding used for PNG previews. Everything is table-free so XPU code can evaluate it.
// Wavelengths are in metres.
#pragma once

#include <cmath>

#include "core/xpu.h"
#include "render/film.h"
#include "render/matrix3.h"

namespace rime::render {

// CIE 1931 2° standard observer, Wyman, Sloan & Shirley, "Simple Analytic Approximations to the
// CIE XYZ Color Matching Functions", JCGT 2(2) 2013, multi-lobe fit: sums of piecewise
// Gaussians exp(-½ t²) with t = (λ - μ)·w, w taken below μ from the first width and above it
// from the second (inverse widths per nm). It is within 0.0006 in linear RGB of the tabulated
// CMFs on soap-film colours (render.md §1.2), and needs no table on the GPU.
RIME_XPU_INLINE double wssLobe(double lambdaNm, double mu, double invWidthBelow,
                               double invWidthAbove) {
    const double t = (lambdaNm - mu) * (lambdaNm < mu ? invWidthBelow : invWidthAbove);
    return std::exp(-0.5 * t * t);
}

RIME_XPU_INLINE Vec3d cie1931Xyz(double wavelength) {
    const double l = wavelength * 1e9;
    return {1.056 * wssLobe(l, 599.8, 0.0264, 0.0323) + 0.362 * wssLobe(l, 442.0, 0.0624, 0.0374) -
                0.065 * wssLobe(l, 501.1, 0.0490, 0.0382),
            0.821 * wssLobe(l, 568.8, 0.0213, 0.0247) + 0.286 * wssLobe(l, 530.9, 0.0613, 0.0322),
            1.217 * wssLobe(l, 437.0, 0.0845, 0.0278) + 0.681 * wssLobe(l, 459.0, 0.0385, 0.0725)};
}

// XYZ (D65-relative) → linear Rec.709 / sRGB primaries (IEC 61966-2-1; render.md §1.2). Its
// inverse maps RGB (1, 1, 1) to the D65 white (0.95047, 1, 1.08883) the matrix was built for,
// so we take the white from the matrix rather than from a second constant.
// A function so device code can use it (namespace-scope constexpr objects are host-only in CUDA).
RIME_XPU_INLINE constexpr Matrix3 xyzToRec709Matrix() {
    return {{{3.2404542, -1.5371385, -0.4985314},
             {-0.9692660, 1.8760108, 0.0415560},
             {0.0556434, -0.2040259, 1.0572252}}};
}
inline constexpr Matrix3 kXyzToRec709 = xyzToRec709Matrix();

Matrix3 rec709ToXyz();
// XYZ of Rec.709 white (= D65 as the matrix defines it).
Vec3d rec709WhiteXyz();

RIME_XPU_INLINE Rgb xyzToRec709(const Vec3d& xyz) {
    const Vec3d v = xyzToRec709Matrix() * xyz;
    return {v.x, v.y, v.z};
}

// Relative luminance Y of linear Rec.709 (the middle row of the inverse matrix).
RIME_XPU_INLINE double luminanceRec709(const Rgb& c) {
    return 0.2126729 * c.r + 0.7151522 * c.g + 0.0721750 * c.b;
}

// Bradford cone-response matrix (Lam 1985, as used by ICC v4 and CIECAM97s).
inline constexpr Matrix3 kBradford = {
    {{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};

// Von Kries adaptation in Bradford cone space: maps XYZ seen under a source white to the
// corresponding colour under the destination white (sourceWhite ↦ destinationWhite exactly).
Matrix3 bradfordAdaptation(const Vec3d& sourceWhite, const Vec3d& destinationWhite);
// The crude alternative Cycles 4.2 used: scale X, Y, Z independently.
Matrix3 xyzScalingAdaptation(const Vec3d& sourceWhite, const Vec3d& destinationWhite);

// Planck's law, spectral radiance of a blackbody in W·sr⁻¹·m⁻³ (wavelength and temperature SI).
RIME_XPU_INLINE double planckRadiance(double wavelength, double temperature) {
    constexpr double h = 6.62607015e-34;  // J s (exact, SI 2019)
    constexpr double c = 299792458.0;     // m/s (exact)
    constexpr double k = 1.380649e-23;    // J/K (exact, SI 2019)
    const double l5 = wavelength * wavelength * wavelength * wavelength * wavelength;
    return 2 * h * c * c / (l5 * std::expm1(h * c / (wavelength * k * temperature)));
}

// sRGB transfer function for 8-bit previews; clamps to [0, 1] first because interference colours
// are often outside the Rec.709 gamut (negative channels) and highlights exceed 1.
RIME_XPU_INLINE double srgbEncode(double linear) {
    const double c = linear > 0 ? (linear < 1 ? linear : 1.0) : 0.0;  // also maps NaN to 0
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

RIME_XPU_INLINE Rgb srgbEncode(const Rgb& linear) {
    return {srgbEncode(linear.r), srgbEncode(linear.g), srgbEncode(linear.b)};
}

// Inverse of srgbEncode on [0, 1] (for reading previews back in tests and tools).
RIME_XPU_INLINE double srgbDecode(double encoded) {
    return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

}  // namespace rime::render
