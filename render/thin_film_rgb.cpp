#include "render/thin_film_rgb.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/parallel.h"

namespace rime::render {

Rgb thinFilmReflectanceRgb(const SpectralGrid& grid, const ThinFilm& film, double thickness,
                           double cosTheta) {
    // Validates once (same checks as thinFilmResponse) and reuses the per-angle interfaces.
    thinFilmResponse(film, cosTheta, thickness, grid.wavelengths().front());
    const FilmInterfaces fi =
        filmInterfaces(film.outerIndex, film.filmIndex, film.outerIndex, cosTheta);
    return grid.integrate(
        [&](double lambda) { return airySum(fi, thickness, lambda).reflectance(); });
}

double ThinFilmRgbTable::nodeThickness(int i) const {
    const auto& o = mOptions;
    if (i < o.thinSamples - 1) return o.thinThickness * i / (o.thinSamples - 1);
    const int j = i - (o.thinSamples - 1);
    if (j == o.thicknessSamples - 1) return o.maxThickness;
    return o.thinThickness + (o.maxThickness - o.thinThickness) * j / (o.thicknessSamples - 1);
}

ThinFilmRgbTable::ThinFilmRgbTable(const ThinFilm& film, const ThinFilmTableOptions& options)
    : mOptions(options) {
    checkThinFilm(film);
    if (!(std::isfinite(options.maxThickness) && options.maxThickness > 0 &&
          options.maxThickness <= 1e-4)) {
        throw InputError("thin film table: maxThickness must lie in (0, 100 µm]");
    }
    if (!(std::isfinite(options.thinThickness) && options.thinThickness > 0 &&
          options.thinThickness < options.maxThickness)) {
        throw InputError("thin film table: thinThickness must lie in (0, maxThickness)");
    }
    const long cells =
        (static_cast<long>(options.thinSamples) + options.thicknessSamples) * options.cosineSamples;
    if (options.thinSamples < 2 || options.thicknessSamples < 2 || options.cosineSamples < 2 ||
        cells > 50'000'000) {
        throw InputError("thin film table: need >= 2 nodes per axis segment and <= 5e7 cells");
    }
    const SpectralGrid grid(options.colour, options.spectralStep);
    mWhite = grid.white();
    const int nd = view().thicknessNodes(), nc = options.cosineSamples;
    const int fineEnd = options.thinSamples - 1;  // first node of the coarse segment
    const double fineStep = options.thinThickness / fineEnd;
    const double coarseStep =
        (options.maxThickness - options.thinThickness) / (options.thicknessSamples - 1);
    mValues.assign(static_cast<std::size_t>(nd) * nc * 3, 0.0f);
    // Rows (one per cosine) are independent, so the result does not depend on the thread count.
    auto buildRow = [&](int j) {
        std::vector<double> acc(static_cast<std::size_t>(nd) * 3, 0.0);
        const double sqrtC = static_cast<double>(j) / (nc - 1);
        const double c = sqrtC * sqrtC;
        const FilmInterfaces fi =
            filmInterfaces(film.outerIndex, film.filmIndex, film.outerIndex, c);
        // A free-standing film with a propagating wave inside has real r23 = -r12, and the Airy
        // sum collapses to R = F s / (1 + F s), s = sin²(δ/2) = (1 - Re e^{iδ}) / 2, with the
        // coefficient of finesse F = 4 R12 / (1 - R12)²: a few flops per node instead of two
        // complex divisions. Other stacks take the general path.
        const bool symmetric = fi.r12s.im == 0 && fi.r12p.im == 0 && fi.r23s.im == 0 &&
                               fi.r23p.im == 0 && fi.r23s.re == -fi.r12s.re &&
                               fi.r23p.re == -fi.r12p.re && fi.cosFilm.im == 0 && !fi.grazing;
        const double r12s = fi.r12s.re * fi.r12s.re, r12p = fi.r12p.re * fi.r12p.re;
        const double finesseS = 4 * r12s / ((1 - r12s) * (1 - r12s));
        const double finesseP = 4 * r12p / ((1 - r12p) * (1 - r12p));
        for (int l = 0; l < grid.size(); ++l) {
            const double lambda = grid.wavelengths()[l];
            const Rgb w = grid.weights()[l];
            const Complex k = airyPhasePerMetre(fi, lambda);
            const Complex fine = expI(k.re * fineStep, k.im * fineStep);
            const Complex coarse = expI(k.re * coarseStep, k.im * coarseStep);
            Complex e{1, 0};
            for (int i = 0; i < nd; ++i) {
                // Advance the phasor by multiplication instead of cos/sin per node, re-anchored
                // every 64 nodes and at the segment change so rounding cannot accumulate.
                if (i % 64 == 0 || i == fineEnd) {
                    const double d = nodeThickness(i);
                    e = expI(k.re * d, k.im * d);
                }
                double r;
                if (i == 0 || fi.grazing) {
                    r = airySum(fi, nodeThickness(i), lambda).reflectance();
                } else if (symmetric) {
                    // ½(a/b + c/g) with a single division.
                    const double half = 0.5 * (1 - e.re);
                    const double a = finesseS * half, c = finesseP * half;
                    const double b = 1 + a, g = 1 + c;
                    r = 0.5 * (a * g + c * b) / (b * g);
                } else {
                    r = airySumFromPhasor(fi, e, std::sqrt(norm2(e))).reflectance();
                }
                acc[3 * i] += r * w.r;
                acc[3 * i + 1] += r * w.g;
                acc[3 * i + 2] += r * w.b;
                e = e * (i < fineEnd ? fine : coarse);
            }
        }
        float* out = mValues.data() + static_cast<std::size_t>(j) * nd * 3;
        for (std::size_t i = 0; i < acc.size(); ++i) out[i] = static_cast<float>(acc[i]);
    };
    core::detail::cpuParallelFor(nc, 1, [&](int64_t begin, int64_t end) {
        for (int64_t j = begin; j < end; ++j) buildRow(static_cast<int>(j));
    });
}

}  // namespace rime::render
