// Shared set-up of the film tests: a Fibonacci sphere (or ellipsoid) set
// with its own neighbourhood and fitted geometry, and area-weighted L2 norms.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/device.h"
#include "core/vec.h"
#include "film/film_solver.h"
#include "film/geometry.h"
#include "film/neighborhood.h"
#include "film/particle_set.h"
#include "film/sampling.h"
#include "spatial/hash_grid.h"

namespace rime::film::testing {

// Mean spacing of n points on a sphere of radius R.
// Bit-for-bit equality of two host copies (determinism tests).
template <typename T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Substeps at the stability limit, tracking what must be conserved: the worst per-step relative
// change of total L volume and surfactant, and the worst L -> E splat volume against L's.
struct ConservationRun {
    FilmDiagnostics start, end;
    double worstVolume = 0, worstSurfactant = 0, worstSplat = 0, elapsed = 0;
};

inline ConservationRun substepsConserving(FilmSolver& f, int substeps) {
    ConservationRun r;
    r.start = f.diagnostics();
    double prevV = r.start.liquidVolume, prevS = r.start.surfactantAmount;
    for (int k = 0; k < substeps; ++k) {
        f.substep(f.limits().limit());
        r.elapsed += f.lastSubstep();
        const FilmDiagnostics d = f.diagnostics();
        r.worstVolume = std::max(r.worstVolume, std::abs(d.liquidVolume / prevV - 1.0));
        r.worstSurfactant = std::max(r.worstSurfactant, std::abs(d.surfactantAmount / prevS - 1.0));
        r.worstSplat = std::max(r.worstSplat, std::abs(d.splattedVolume / d.liquidVolume - 1.0));
        prevV = d.liquidVolume;
        prevS = d.surfactantAmount;
    }
    r.end = f.diagnostics();
    return r;
}

inline float sphereSpacing(int64_t n, float R) {
    return static_cast<float>(std::sqrt(4.0 * M_PI * R * R / static_cast<double>(n)));
}

// A sampled surface with its grid, self neighbourhood (radius h) and
// geometry (PCA/fit normals, curvature where carried, density areas).
struct SurfaceFixture {
    ParticleSet set;
    spatial::HashGrid grid;
    Neighborhood self;
    float h = 0.0f;

    SurfaceFixture(SetKind kind, core::Device d) : set(kind, d), grid(d) {}

    void finish(float radius) {
        h = radius;
        grid.build(set.span<Attr::Position>(), h);
        self = findNeighbors(grid, set.span<Attr::Position>(), h);
        updateGeometry(set, self);
    }
};

inline SurfaceFixture makeSphere(SetKind kind, core::Device d, int64_t n, float R, float radiusInSpacings) {
    SurfaceFixture f(kind, d);
    sampleFibonacciSphere(f.set, n, R);
    f.finish(radiusInSpacings * sphereSpacing(n, R));
    return f;
}

// sqrt(sum a |e|^2) / sqrt(sum a |ref|^2), or / scale when ref is zero.
struct L2 {
    double err2 = 0.0, ref2 = 0.0, area = 0.0;
    void add(double a, double e, double ref) {
        err2 += a * e * e;
        ref2 += a * ref * ref;
        area += a;
    }
    double relative() const { return std::sqrt(err2 / ref2); }
    double rms() const { return std::sqrt(err2 / area); }
};

}  // namespace rime::film::testing
