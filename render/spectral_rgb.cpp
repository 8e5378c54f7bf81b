#include "render/spectral_rgb.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace rime::render {
namespace {

void checkOptions(const SpectralRgbOptions& o) {
    if (o.illuminant == IlluminantModel::Planck &&
        !(std::isfinite(o.temperature) && o.temperature >= 1000 && o.temperature <= 100000)) {
        throw InputError("spectral rgb: blackbody temperature must lie in [1000, 100000] K, got " +
                         std::to_string(o.temperature));
    }
    if (!(std::isfinite(o.minWavelength) && std::isfinite(o.maxWavelength) &&
          o.minWavelength >= 300e-9 && o.maxWavelength <= 900e-9 &&
          o.maxWavelength - o.minWavelength >= 100e-9)) {
        throw InputError(
            "spectral rgb: wavelength range must lie within 300-900 nm and span >= 100 nm");
    }
}

// XYZ-to-RGB for spectra weighted by S·CMF whose (unnormalised) white is sourceWhite, with the
// luminance normalisation folded in.
Matrix3 conversionFor(const SpectralRgbOptions& o, Vec3d sourceWhite) {
    const double y = sourceWhite.y;
    sourceWhite = {sourceWhite.x / y, 1.0, sourceWhite.z / y};
    const Vec3d d65 = rec709WhiteXyz();
    const Matrix3 adapt = o.adaptation == WhiteAdaptation::Bradford
                              ? bradfordAdaptation(sourceWhite, d65)
                              : xyzScalingAdaptation(sourceWhite, d65);
    Matrix3 m = kXyzToRec709 * adapt;
    for (auto& row : m.m) {
        for (double& v : row) v /= y;
    }
    return m;
}

double illuminantScale(const SpectralRgbOptions& o) {
    return o.illuminant == IlluminantModel::Planck ? 1.0 / planckRadiance(560e-9, o.temperature)
                                                   : 1.0;
}

Vec3d weightedCmf(const SpectralRgbOptions& o, double wavelength) {
    const Vec3d c = cie1931Xyz(wavelength);
    const double s = illuminantPower(o.illuminant, o.temperature, illuminantScale(o), wavelength);
    return {s * c.x, s * c.y, s * c.z};
}

}  // namespace

SpectralToRgb makeSpectralToRgb(const SpectralRgbOptions& options) {
    checkOptions(options);
    const double step = 0.05e-9;
    const int n =
        static_cast<int>(std::lround((options.maxWavelength - options.minWavelength) / step));
    const double h = (options.maxWavelength - options.minWavelength) / n;
    Vec3d white;
    for (int i = 0; i < n; ++i) {
        const Vec3d v = weightedCmf(options, options.minWavelength + (i + 0.5) * h);
        white.x += v.x * h;
        white.y += v.y * h;
        white.z += v.z * h;
    }
    SpectralToRgb s;
    s.xyzToRgb = conversionFor(options, white);
    s.illuminant = options.illuminant;
    s.temperature = options.temperature;
    s.illuminantScale = illuminantScale(options);
    s.minWavelength = options.minWavelength;
    s.maxWavelength = options.maxWavelength;
    return s;
}

SpectralGrid::SpectralGrid(const SpectralRgbOptions& options, double step) {
    checkOptions(options);
    if (!(std::isfinite(step) && step >= 0.01e-9 && step <= 20e-9)) {
        throw InputError("spectral grid: step must lie in [0.01, 20] nm, got " +
                         std::to_string(step * 1e9) + " nm");
    }
    // Samples at min, min + step, ... up to max inclusive (the CIE tables' convention).
    const int n = static_cast<int>(
                      std::floor((options.maxWavelength - options.minWavelength) / step + 1e-9)) +
                  1;
    std::vector<Vec3d> xyz(n);
    Vec3d white;
    mWavelengths.resize(n);
    for (int i = 0; i < n; ++i) {
        mWavelengths[i] = options.minWavelength + i * step;
        xyz[i] = weightedCmf(options, mWavelengths[i]);
        white.x += xyz[i].x;
        white.y += xyz[i].y;
        white.z += xyz[i].z;
    }
    const Matrix3 m = conversionFor(options, white);
    mWeights.resize(n);
    for (int i = 0; i < n; ++i) {
        const Vec3d v = m * xyz[i];
        mWeights[i] = {v.x, v.y, v.z};
        mWhite.r += v.x;
        mWhite.g += v.y;
        mWhite.b += v.z;
    }
}

}  // namespace rime::render
