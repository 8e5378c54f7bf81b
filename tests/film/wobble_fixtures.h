// The l = 2 wobble of a closed film: its signed amplitude, a damped-cosine fit, and the analytic
// frequency and decay of the model (docs/design/film.md, *The l = 2 wobble*).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>
#include "film/film_solver.h"
#include "film/tangential.h"
#include "film_solver_fixtures.h"

namespace wobble_fixtures {

using namespace film_solver_fixtures;

// The signed aspect excess along x: sqrt(Ixx / ((Iyy + Izz) / 2)) - 1 of E's area-weighted second
// moment about its centroid. Positive when the film is prolate along x.
inline double signedAspectX(const FilmSolver& f) {
    double m[3][3], r = 0;
    secondMoment(f, m, &r);
    return std::sqrt(m[0][0] / (0.5 * (m[1][1] + m[2][2]))) - 1.0;
}

// a(t) = e^{-lambda t} (c cos wt + s sin wt) + offset, least squares: for each (w, lambda) the
// three linear coefficients are solved exactly; (w, lambda) by a coarse grid, then by shrinking
// pattern search.
struct DampedCosine {
    double omega = 0, decay = 0, amplitude = 0, offset = 0, rms = 0;
};

inline double fitLinear(const std::vector<double>& t, const std::vector<double>& a, double w,
                        double lam, DampedCosine* out) {
    double M[3][3] = {}, r[3] = {};
    for (size_t k = 0; k < t.size(); ++k) {
        const double e = std::exp(-lam * t[k]);
        const double b[3] = {e * std::cos(w * t[k]), e * std::sin(w * t[k]), 1.0};
        for (int i = 0; i < 3; ++i) {
            r[i] += b[i] * a[k];
            for (int j = 0; j < 3; ++j) M[i][j] += b[i] * b[j];
        }
    }
    // Gaussian elimination with partial pivoting on the 3 x 3 normal equations.
    int p[3] = {0, 1, 2};
    for (int i = 0; i < 3; ++i) {
        int best = i;
        for (int j = i + 1; j < 3; ++j)
            if (std::abs(M[p[j]][i]) > std::abs(M[p[best]][i])) best = j;
        std::swap(p[i], p[best]);
        for (int j = i + 1; j < 3; ++j) {
            const double f = M[p[j]][i] / M[p[i]][i];
            for (int k = i; k < 3; ++k) M[p[j]][k] -= f * M[p[i]][k];
            r[p[j]] -= f * r[p[i]];
        }
    }
    double x[3];
    for (int i = 2; i >= 0; --i) {
        double s = r[p[i]];
        for (int k = i + 1; k < 3; ++k) s -= M[p[i]][k] * x[k];
        x[i] = s / M[p[i]][i];
    }
    double ss = 0;
    for (size_t k = 0; k < t.size(); ++k) {
        const double e = std::exp(-lam * t[k]);
        const double m = e * (x[0] * std::cos(w * t[k]) + x[1] * std::sin(w * t[k])) + x[2];
        ss += (m - a[k]) * (m - a[k]);
    }
    if (out) {
        out->omega = w;
        out->decay = lam;
        out->amplitude = std::hypot(x[0], x[1]);
        out->offset = x[2];
        out->rms = std::sqrt(ss / t.size());
    }
    return ss;
}

inline DampedCosine fitDampedCosine(const std::vector<double>& t, const std::vector<double>& a,
                                    double omegaGuess) {
    double bw = omegaGuess, bl = 0, best = 1e300;
    for (double w = 0.5 * omegaGuess; w <= 1.5 * omegaGuess; w += 0.005 * omegaGuess)
        for (double l = 0; l <= 0.5 * omegaGuess; l += 0.005 * omegaGuess) {
            const double s = fitLinear(t, a, w, l, nullptr);
            if (s < best) best = s, bw = w, bl = l;
        }
    double dw = 0.005 * omegaGuess, dl = 0.005 * omegaGuess;
    for (int it = 0; it < 200 && dw > 1e-9 * omegaGuess; ++it) {
        bool moved = false;
        const double cand[4][2] = {{bw + dw, bl}, {bw - dw, bl}, {bw, bl + dl}, {bw, bl - dl}};
        for (const auto& c : cand) {
            const double s = fitLinear(t, a, c[0], c[1], nullptr);
            if (s < best) best = s, bw = c[0], bl = c[1], moved = true;
        }
        if (!moved) dw *= 0.5, dl *= 0.5;
    }
    DampedCosine d;
    fitLinear(t, a, bw, bl, &d);
    return d;
}

// The model's l = 2 mode of a closed film of radius R (docs/design/film.md, *The l = 2 wobble*):
// normal inertia m = rho eta + rho_air l_air, the tangential flow slaved to keep the film's area
// element (its elastic waves are ~15x faster than the wobble), adding (2/3) rho eta of inertia
// and (2/3) c_d of drag; the enclosed gas does not enter at first order.
struct WobbleModel {
    double omega0 = 0, decay = 0, omega = 0, tension = 0;
};

inline WobbleModel analyticWobble(const FilmSetup& s, double R) {
    const FilmParams& p = s.params;
    const double gamma = p.surfaceTension0 - p.marangoniScale * p.gasConstant *
                                                 p.ambientTemperature * s.concentration;
    const double rhoEta = p.density * s.thickness;
    const double m = rhoEta + p.airDensity * p.airAddedMassLength + (2.0 / 3.0) * rhoEta;
    const double cd = p.airDrag * (1.0 + 2.0 / 3.0);
    WobbleModel w;
    w.tension = gamma;
    w.omega0 = std::sqrt(2.0 * gamma * 4.0 / (m * R * R));
    w.decay = cd / (2.0 * m);
    w.omega = std::sqrt(w.omega0 * w.omega0 - w.decay * w.decay);
    return w;
}

}  // namespace wobble_fixtures
