// The film solver tests' and studies' shared set-ups: MELP's bubble [Deng2022] and its variants,
// the shipped scenes at test size, shape measures and bitwise snapshots.
#pragma once

#include <gtest/gtest.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
#include "core/concurrent.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/symmetric_eigen3.h"
#include "film/film_solver.h"
#include "film_test_util.h"
#include "support/devices.h"

namespace film_solver_fixtures {

using rime::core::Device;

using rime::core::Vec3f;

using namespace rime::film;

using namespace rime::surface;

// Mean distance of E from its area-weighted centroid, and the aspect ratio sqrt(lmax/lmin) of
// the area-weighted second moment of E about it.
struct Shape {
    double radius = 0, aspect = 0;
};

// E's area-weighted second moment m about its area-weighted centroid, and the mean distance r
// of E from that centroid.
inline void secondMoment(const FilmSolver& f, double m[3][3], double* r) {
    const auto P = f.eulerian().buffer<Attr::Position>().toHost();
    const auto A = f.eulerian().buffer<Attr::Area>().toHost();
    double sa = 0, c[3] = {0, 0, 0};
    for (size_t i = 0; i < P.size(); ++i) {
        sa += A[i];
        for (int k = 0; k < 3; ++k) c[k] += A[i] * double(P[i][k]);
    }
    for (double& x : c) x /= sa;
    *r = 0;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m[a][b] = 0;
    for (size_t i = 0; i < P.size(); ++i) {
        const double d[3] = {P[i].x - c[0], P[i].y - c[1], P[i].z - c[2]};
        *r += std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / P.size();
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) m[a][b] += A[i] * d[a] * d[b] / sa;
    }
}

inline Shape measureShape(const FilmSolver& f) {
    double m[3][3], r = 0;
    secondMoment(f, m, &r);
    double values[3], vectors[3][3];
    rime::core::symmetricEigen3(m, values, vectors);
    const double lmax = std::max({values[0], values[1], values[2]});
    const double lmin = std::min({values[0], values[1], values[2]});
    return {r, std::sqrt(lmax / lmin)};
}

// Area-weighted mean of the velocity's component toward +z along the surface (the polar
// direction toward the north pole), over E points away from the poles.
inline double meanUpwardSurfaceVelocity(const FilmSolver& f) {
    const auto P = f.eulerian().buffer<Attr::Position>().toHost();
    const auto N = f.eulerian().buffer<Attr::Normal>().toHost();
    const auto V = f.eulerian().buffer<Attr::Velocity>().toHost();
    const auto A = f.eulerian().buffer<Attr::Area>().toHost();
    double s = 0, sa = 0;
    for (size_t i = 0; i < P.size(); ++i) {
        const Vec3f ez{0, 0, 1};
        const Vec3f up = ez - N[i] * dot(ez, N[i]);
        const float len = length(up);
        if (len < 0.2f) continue;
        s += A[i] * dot(V[i], up) / len;
        sa += A[i];
    }
    return s / sa;
}

// Substeps at the limit, printing and returning meanUpwardSurfaceVelocity after each; every
// eq. (9) solve must converge (a failure, and the substeps stop, otherwise).
inline std::vector<double> upwardVelocityPerSubstep(FilmSolver& f, int substeps) {
    std::vector<double> up;
    for (int k = 0; k < substeps; ++k) {
        f.substep(f.limits().limit());
        if (!f.lastSolve().converged) {
            ADD_FAILURE() << "eq. (9) did not converge at substep " << k << ": residual "
                          << f.lastSolve().residual;
            break;
        }
        up.push_back(meanUpwardSurfaceVelocity(f));
        std::printf(" %+.3e", up.back());
    }
    return up;
}

inline FilmSetup bubble() {
    FilmSetup s;  // defaults: sphere R = 5 cm, 1200 E, 20000 L
    return s;
}

// A wobbling bubble: a 5.5 x 5 x 5 cm ellipsoid, default drag, gravity off.
inline FilmSetup wobblingBubble() {
    FilmSetup s = bubble();
    s.shape = FilmShape::ellipsoid({0.055f, 0.05f, 0.05f});
    s.params.gravity = {0, 0, 0};
    return s;
}

// The larger root c of R = c cosh(d / c): the stable catenoid between rings of radius R at
// z = -+d (bisection above the fold at d / c = 1.19968).
inline double catenoidNeck(double R, double d) {
    double lo = d / 1.19967864, hi = R;
    for (int k = 0; k < 200; ++k) {
        const double c = 0.5 * (lo + hi);
        (c * std::cosh(d / c) > R ? hi : lo) = c;
    }
    return 0.5 * (lo + hi);
}

struct Snapshot {
    std::vector<Vec3f> eP, eV, lP, lV, lN;
    std::vector<float> lEta, eEta;
    double pressure = 0;
};

// The scenes of scenes/film/ (their [film] tables; the sizes are the scenes' 1200 E / 20000 L,
// the catenoid's and the star's 600 / 10000).
enum class Scene { Sphere, Ellipsoid, Dome, Catenoid, Star };

constexpr Scene kScenes[] = {Scene::Sphere, Scene::Ellipsoid, Scene::Dome, Scene::Catenoid,
                             Scene::Star};

inline const char* sceneName(Scene k) {
    switch (k) {
        case Scene::Sphere: return "floating bubble (sphere)";
        case Scene::Ellipsoid: return "floating bubble (ellipsoid)";
        case Scene::Dome: return "swaying dome in wind";
        case Scene::Catenoid: return "catenoid";
        case Scene::Star: return "star in its frame";
    }
    return "";
}

inline FilmSetup sceneSetup(Scene k) {
    FilmSetup s = bubble();
    switch (k) {
        case Scene::Sphere: s.params.temperatureGradient = {0, 0, -300}; break;
        case Scene::Ellipsoid:
            s.shape = FilmShape::ellipsoid({0.06f, 0.048f, 0.048f});
            s.params.airDrag = 0.2;
            break;
        case Scene::Dome:
            s.shape = FilmShape::dome(0.05f, 0.05f);
            s.params.wind = {0.5f, 0, 0};
            s.params.temperatureGradient = {0, 0, -300};
            break;
        case Scene::Catenoid:
            s.shape = FilmShape::catenoid(0.05f, 2.0 * 0.025f);
            s.closed = false;
            s.eCount = 600;
            s.lCount = 10000;
            break;
        case Scene::Star:
            s.shape = FilmShape::star(0.05f, 0.019f);
            s.closed = false;
            s.eCount = 600;
            s.lCount = 10000;
            s.params.wind = {0.0f, 0.0f, 1.0f};
            s.params.airDrag = 0.7;
            s.params.temperatureGradient = {300.0f, 0.0f, 0.0f};
            break;
    }
    return s;
}

// One float ulp, up or down by a hash of the index: the size of a rounding difference.
inline float ulpNudge(float x, uint64_t i) {
    const bool up = (rime::core::hashKeys(7, i, 0, 0) & 1u) != 0;
    return std::nextafter(x, up ? INFINITY : -INFINITY);
}

// Moves every L position component (and, with `thickness`, every L thickness) by one ulp.
inline void nudgeL(FilmSolver& f, bool thickness) {
    ParticleSet& l = f.lagrangianMutable();
    std::vector<Vec3f> P = l.buffer<Attr::Position>().toHost();
    std::vector<float> eta = l.buffer<Attr::Thickness>().toHost();
    for (size_t i = 0; i < P.size(); ++i) {
        P[i] = {ulpNudge(P[i].x, 4 * i), ulpNudge(P[i].y, 4 * i + 1), ulpNudge(P[i].z, 4 * i + 2)};
        if (thickness) eta[i] = ulpNudge(eta[i], 4 * i + 3);
    }
    l.buffer<Attr::Position>().copyFromHost(P);
    l.buffer<Attr::Thickness>().copyFromHost(eta);
}

inline Snapshot snapshotOf(const FilmSolver& f) {
    return {f.eulerian().buffer<Attr::Position>().toHost(),
            f.eulerian().buffer<Attr::Velocity>().toHost(),
            f.lagrangian().buffer<Attr::Position>().toHost(),
            f.lagrangian().buffer<Attr::Velocity>().toHost(),
            f.lagrangian().buffer<Attr::Normal>().toHost(),
            f.lagrangian().buffer<Attr::Thickness>().toHost(),
            f.eulerian().buffer<Attr::Thickness>().toHost(),
            f.diagnostics().gasExcessPressure};
}

// `perturbed`: every L position component and thickness first moved by one ulp, the reference
// for how far rounding-level differences grow over the run. `multigrid`: eq. (9) preconditioned
// by the multigrid (by default only from FilmParams::multigridMinRows E points, far above the
// test scenes' sizes).
inline Snapshot run(Device d, int steps, Scene scene = Scene::Sphere, bool perturbed = false,
                    bool multigrid = false) {
    FilmSetup setup = sceneSetup(scene);
    if (multigrid) setup.params.multigridMinRows = 0;
    FilmSolver f(d, setup);
    if (perturbed) nudgeL(f, true);
    for (int k = 0; k < steps; ++k) f.substep(f.limits().limit());
    return snapshotOf(f);
}

using rime::film::testing::sameBits;

// The same bits in every field.
inline void expectSameBits(const Snapshot& a, const Snapshot& b) {
    EXPECT_TRUE(sameBits(a.eP, b.eP));
    EXPECT_TRUE(sameBits(a.eV, b.eV));
    EXPECT_TRUE(sameBits(a.lP, b.lP));
    EXPECT_TRUE(sameBits(a.lV, b.lV));
    EXPECT_TRUE(sameBits(a.lN, b.lN));
    EXPECT_TRUE(sameBits(a.lEta, b.lEta));
    EXPECT_TRUE(sameBits(a.eEta, b.eEta));
    EXPECT_EQ(a.pressure, b.pressure);
}

// 5 substeps of `scene` with 1 and with 2 threads.
inline void expectThreadCountIndependent(Scene scene, bool multigrid) {
    rime::core::setThreadCount(1);
    const Snapshot a = run(Device::Cpu, 5, scene, false, multigrid);
    rime::core::setThreadCount(2);
    const Snapshot b = run(Device::Cpu, 5, scene, false, multigrid);
    rime::core::setThreadCount(0);
    expectSameBits(a, b);
}

inline double relDiff(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
    double d = 0, r = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        d += lengthSquared(a[i] - b[i]);
        r += lengthSquared(b[i]);
    }
    return std::sqrt(d / r);
}

inline double relDiff(const std::vector<float>& a, const std::vector<float>& b) {
    double d = 0, r = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        d += double(a[i] - b[i]) * (a[i] - b[i]);
        r += double(b[i]) * b[i];
    }
    return std::sqrt(d / r);
}

}  // namespace film_solver_fixtures
