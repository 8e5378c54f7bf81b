// FilmSolver's set-up: E and L sampled on the film's shape (shapes.h), pinned boundaries, the
// initial amounts and the enclosed gas. Compiled by nvcc in CUDA builds.
#include "film/film_solver.h"

#include <numbers>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "film/normal_forces.h"
#include "film/shapes.h"
#include "film/stability_guard.h"
#include "film/tangential.h"
#include "film/thickness_temperature.h"
#include "surface/geometry.h"
#include "surface/sampling.h"
#include "surface/spatial_order.h"

namespace rime::film {

using core::Vec3d;
using core::Vec3f;
using surface::Attr;
using surface::computeAreas;
using surface::findNeighbors;
using surface::Neighborhood;
using surface::OpenEdge;
using surface::ParticleSet;
using surface::sampleFibonacciEllipsoid;
using surface::sampleFibonacciSphere;
using surface::SetKind;
using surface::sortAlongMortonCurve;

namespace {

// Positions and normals into a zeroed set, ids = indices.
void storeSample(ParticleSet& set, const std::vector<Vec3f>& P, const std::vector<Vec3f>& N) {
    std::vector<int64_t> id(P.size());
    for (size_t i = 0; i < id.size(); ++i) id[i] = static_cast<int64_t>(i);
    set.resize(static_cast<int64_t>(P.size()));
    set.zero();
    set.buffer<Attr::Position>().copyFromHost(P);
    set.buffer<Attr::Normal>().copyFromHost(N);
    set.buffer<Attr::Id>().copyFromHost(id);
}

// A cylinder of radius R between z = c.z -+ d: rows of equal z from ring to ring, alternate rows
// turned by half a step (a near-hexagonal lattice), outward radial normals. Returns the row
// spacing.
double sampleTube(ParticleSet& set, int64_t n, double R, double d, Vec3f c) {
    const double dx = std::sqrt(2.0 * std::numbers::pi * R * 2.0 * d / static_cast<double>(n));
    const int64_t nTheta = std::max<int64_t>(8, std::llround(2.0 * std::numbers::pi * R / dx));
    const int64_t nz = std::max<int64_t>(3, std::llround(2.0 * d / dx) + 1);
    const int64_t count = nTheta * nz;
    std::vector<Vec3f> P(static_cast<size_t>(count)), N(P.size());
    for (int64_t k = 0; k < nz; ++k) {
        const double z = -d + 2.0 * d * static_cast<double>(k) / static_cast<double>(nz - 1);
        for (int64_t j = 0; j < nTheta; ++j) {
            const double t = 2.0 * std::numbers::pi *
                             (static_cast<double>(j) + 0.5 * static_cast<double>(k % 2)) /
                             static_cast<double>(nTheta);
            const size_t i = static_cast<size_t>(k * nTheta + j);
            N[i] = {static_cast<float>(std::cos(t)), static_cast<float>(std::sin(t)), 0.0f};
            P[i] = c + Vec3f{static_cast<float>(R * std::cos(t)),
                             static_cast<float>(R * std::sin(t)), static_cast<float>(z)};
        }
    }
    storeSample(set, P, N);
    return 2.0 * d / static_cast<double>(nz - 1);
}

// A hemisphere of radius R on the plane z = c.z: a foot ring of points at z = c.z spaced like
// the rest, and the upper half of a Fibonacci sphere above half a spacing. Outward normals.
// Returns the spacing.
double sampleDome(ParticleSet& set, int64_t n, double R, Vec3f c) {
    const double dx = std::sqrt(2.0 * std::numbers::pi * R * R / static_cast<double>(n));
    const int64_t nRing = std::max<int64_t>(8, std::llround(2.0 * std::numbers::pi * R / dx));
    const int64_t nSphere = 2 * std::max<int64_t>(n - nRing, 8);
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0)), zMin = 0.5 * dx / R;
    std::vector<Vec3f> P, N;
    for (int64_t j = 0; j < nRing; ++j) {
        const double t =
            2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(nRing);
        N.push_back({static_cast<float>(std::cos(t)), static_cast<float>(std::sin(t)), 0.0f});
        P.push_back(c + N.back() * static_cast<float>(R));
    }
    for (int64_t k = 0; k < nSphere; ++k) {
        const double z = 1.0 - (2.0 * static_cast<double>(k) + 1.0) / static_cast<double>(nSphere);
        if (z < zMin) break;
        const double s = std::sqrt(std::max(0.0, 1.0 - z * z)),
                     phi = golden * static_cast<double>(k);
        N.push_back({static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                     static_cast<float>(z)});
        P.push_back(c + N.back() * static_cast<float>(R));
    }
    storeSample(set, P, N);
    return dx;
}

// 1 where z - c.z < margin (on the foot, or near it).
core::Buffer<uint8_t> footMask(const ParticleSet& set, Vec3f c, double margin) {
    const std::vector<Vec3f> P = set.buffer<Attr::Position>().toHost();
    std::vector<uint8_t> m(P.size());
    for (size_t i = 0; i < P.size(); ++i) m[i] = P[i].z - c.z < margin ? 1 : 0;
    return core::Buffer<uint8_t>::fromHost(set.device(), m);
}

// The shape's dimensions in single precision, the precision the samplers work in.
struct ShapeDims {
    Vec3f center, semiAxes;
    float radius = 0, halfHeight = 0, innerRadius = 0;
};

ShapeDims dims(const FilmShape& shape) {
    auto f = [](const Vec3d& v) {
        return Vec3f{static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
    };
    return {f(shape.center), f(shape.semiAxes), static_cast<float>(shape.radius),
            static_cast<float>(0.5 * shape.height), static_cast<float>(shape.innerRadius)};
}

// A flat star spanning its frame: points ON the frame (each of its 10 edges cut into segments of
// about the lattice constant, the corners included) and film/shapes.h's clipped hexagonal
// lattice inside it, less the lattice points within half a lattice constant of the frame (the
// clipped lattice stops anywhere up to a row short of the outline, so on its own it would leave
// the frame bare, the film's edge free). About n points (the interior count is corrected a few
// times for the points dropped); normals +z. Returns the lattice's row spacing.
double sampleStar(ParticleSet& set, int64_t n, const FilmShape& star) {
    const double area = star.area();
    const std::vector<Vec3d> corners = starFrameCorners(star);
    auto lattice = [&](int64_t count) {
        return std::sqrt(2.0 * area /
                         (std::sqrt(3.0) * static_cast<double>(count)));  // hexagonal, n points
    };
    const double edge = length(corners[1] - corners[0]);
    const int64_t perEdge = std::max<int64_t>(1, std::llround(edge / lattice(n)));
    std::vector<Vec3f> P;
    for (size_t k = 0; k < corners.size(); ++k) {
        const Vec3d a = corners[k], b = corners[(k + 1) % corners.size()];
        for (int64_t j = 0; j < perEdge; ++j) {
            const Vec3d x = a + (b - a) * (static_cast<double>(j) / static_cast<double>(perEdge));
            P.push_back(
                {static_cast<float>(x.x), static_cast<float>(x.y), static_cast<float>(x.z)});
        }
    }
    const int64_t onFrame = static_cast<int64_t>(P.size());
    if (n - onFrame < onFrame)
        throw InputError("film: " + std::to_string(n) + " particles cannot resolve the star (" +
                         std::to_string(onFrame) + " of them on the frame): use more");
    std::vector<Vec3f> inside;
    double a = lattice(n - onFrame);
    for (int64_t want = n - onFrame, pass = 0; pass < 4; ++pass) {
        const ShapeSample sample = sampleShape(star, want);
        a = lattice(want);
        inside.clear();
        for (const Vec3f& x : sample.positions)
            if (starFrameDistance(star, {x.x, x.y, x.z}) < -0.5 * a) inside.push_back(x);
        const int64_t missing = n - onFrame - static_cast<int64_t>(inside.size());
        if (missing == 0) break;
        want += missing;
    }
    P.insert(P.end(), inside.begin(), inside.end());
    std::vector<Vec3f> N(P.size(), Vec3f{0.0f, 0.0f, 1.0f});
    storeSample(set, P, N);
    return 0.5 * std::sqrt(3.0) * a;
}

// 1 where the in-plane distance to the star's frame is below margin (inside or out).
core::Buffer<uint8_t> frameMask(const ParticleSet& set, const FilmShape& star, double margin) {
    const std::vector<Vec3f> P = set.buffer<Attr::Position>().toHost();
    std::vector<uint8_t> m(P.size());
    for (size_t i = 0; i < P.size(); ++i)
        m[i] = std::abs(starFrameDistance(star, {P[i].x, P[i].y, P[i].z})) < margin ? 1 : 0;
    return core::Buffer<uint8_t>::fromHost(set.device(), m);
}

// 1 where |z - c.z| > d - margin (on a ring, or near one).
core::Buffer<uint8_t> ringMask(const ParticleSet& set, Vec3f c, double d, double margin) {
    const std::vector<Vec3f> P = set.buffer<Attr::Position>().toHost();
    std::vector<uint8_t> m(P.size());
    for (size_t i = 0; i < P.size(); ++i) m[i] = std::abs(P[i].z - c.z) > d - margin ? 1 : 0;
    return core::Buffer<uint8_t>::fromHost(set.device(), m);
}

void validate(const FilmSetup& s) {
    auto fail = [](const std::string& what) { throw InputError("film: " + what); };
    if (s.eCount < 50 || s.lCount < s.eCount)
        fail("need at least 50 E particles and no fewer L than E");
    if (s.lCount > 0xFFFFFFFFll) fail("too many L particles");
    if (!(s.thickness > 0) || !(s.concentration >= 0))
        fail("thickness must be > 0 and concentration >= 0");
    const ShapeDims g = dims(s.shape);
    if (!(s.timeStep >= 0)) fail("time step must be >= 0");
    switch (s.shape.kind) {
        case ShapeKind::Sphere:
            if (!(g.radius > 0)) fail("radius must be positive");
            break;
        case ShapeKind::Ellipsoid:
            if (!(g.semiAxes.x > 0 && g.semiAxes.y > 0 && g.semiAxes.z > 0))
                fail("semi-axes must be positive");
            if (g.center != Vec3f{}) fail("an ellipsoid is centred on the origin");
            break;
        case ShapeKind::Dome:
            // The film starts as a hemisphere: its foot meets the ground at a right angle.
            if (!(g.radius > 0) || s.shape.height != s.shape.radius)
                fail("a dome starts as a hemisphere: its height must equal its radius");
            break;
        case ShapeKind::Catenoid:
            if (s.closed || !(g.radius > 0) || !(g.halfHeight > 0))
                fail(
                    "a catenoid is open (closed = false) with positive ring radius and separation");
            break;
        case ShapeKind::Star:
            if (!(g.radius > 0) || !(g.innerRadius > 0 && g.innerRadius < g.radius)) {
                std::ostringstream m;
                m << "a star needs 0 < inner radius < radius, got inner radius " << g.innerRadius
                  << " m and radius " << g.radius << " m";
                fail(m.str());
            }
            if (s.closed)
                fail("a star is an open film in its frame (closed = false): it encloses no gas");
            break;
    }
    const FilmParams& p = s.params;
    if (!(p.density > 0) || !(p.surfaceTension0 > 0) || !(p.supportFactor >= 2))
        fail("density and surface tension must be positive, support factor >= 2");
    if (!(p.minThickness > 0 && p.maxThickness > p.minThickness))
        fail("thickness bounds are inverted");
}

}  // namespace

FilmSolver::FilmSolver(core::Device device, FilmSetup setup)
    : mDevice(device),
      mSetup(std::move(setup)),
      mP(mSetup.params),
      mE(SetKind::E, device),
      mL(SetKind::L, device),
      mEGrid(device),
      mLGrid(device),
      mSaved{{ParticleSet(SetKind::E, device), ParticleSet(SetKind::L, device)},
             {ParticleSet(SetKind::E, device), ParticleSet(SetKind::L, device)}},
      mPhases(device),
      mReadback(device, 1) {
    validate(mSetup);
    const FilmSetup& s = mSetup;
    const ShapeDims g = dims(s.shape);
    const ShapeKind kind = s.shape.kind;
    mCenter = g.center;
    // Both sets on the same analytic surface with exact normals; areas from the density.
    double meanRadius = g.radius;
    double eRow = 0, lRow = 0;
    if (kind == ShapeKind::Dome) {
        eRow = sampleDome(mE, s.eCount, g.radius, g.center);
        lRow = sampleDome(mL, s.lCount, g.radius, g.center);
        meanRadius = g.radius / std::sqrt(2.0);  // 4 pi r^2 = the dome's area
    } else if (kind == ShapeKind::Catenoid) {
        eRow = sampleTube(mE, s.eCount, g.radius, g.halfHeight, g.center);
        lRow = sampleTube(mL, s.lCount, g.radius, g.halfHeight, g.center);
        meanRadius = std::sqrt(g.radius * g.halfHeight);  // 4 pi r^2 = the tube's area
    } else if (kind == ShapeKind::Star) {
        const FilmShape& star = s.shape;
        eRow = sampleStar(mE, s.eCount, star);
        lRow = sampleStar(mL, s.lCount, star);
        meanRadius =
            std::sqrt(star.area() / (4.0 * std::numbers::pi));  // 4 pi r^2 = the star's area
    } else if (kind == ShapeKind::Sphere) {
        sampleFibonacciSphere(mE, s.eCount, g.radius, g.center);
        sampleFibonacciSphere(mL, s.lCount, g.radius, g.center);
    } else {
        sampleFibonacciEllipsoid(mE, s.eCount, g.semiAxes);
        sampleFibonacciEllipsoid(mL, s.lCount, g.semiAxes);
        meanRadius = std::cbrt(double(g.semiAxes.x) * g.semiAxes.y * g.semiAxes.z);
    }
    mSpacing = std::sqrt(4.0 * std::numbers::pi * meanRadius * meanRadius /
                         static_cast<double>(mE.size()));
    mH = mP.supportFactor * mSpacing;
    const double lSpacing = std::sqrt(4.0 * std::numbers::pi * meanRadius * meanRadius /
                                      static_cast<double>(mL.size()));
    // Storage along the Morton curve (spatial_order.h), before anything is derived per index.
    sortAlongMortonCurve(mE, static_cast<float>(mSpacing));
    sortAlongMortonCurve(mL, static_cast<float>(lSpacing));
    {
        // L areas once, from L's own density (radius 4 dx_L); afterwards area = volume / eta.
        spatial::HashGrid grid(device);
        const float hl = static_cast<float>(4.0 * lSpacing);
        grid.build(mL.span<Attr::Position>(), hl);
        const Neighborhood self = findNeighbors(grid, mL.span<Attr::Position>(), hl);
        computeAreas(device, mL.span<Attr::Position>(), mL.span<Attr::Normal>(), self,
                     mL.span<Attr::Area>());
    }
    initialiseL(device, mL, mP, s.thickness, s.concentration);
    const int64_t ne = mE.size();
    if (kind == ShapeKind::Catenoid) {
        mEPinned = ringMask(mE, g.center, g.halfHeight, 0.25 * eRow);
        mLPinned = ringMask(mL, g.center, g.halfHeight, 0.25 * lRow);
        mEFrozen = mEPinned.to(device);
        mEdge.kind = OpenEdge::Kind::Rings;
        mEdge.center = g.center;
        mEdge.radius = g.radius;
        mEdge.halfHeight = g.halfHeight;
    } else if (kind == ShapeKind::Dome) {
        mEPinned = footMask(mE, g.center, 0.25 * eRow);
        mLPinned = footMask(mL, g.center, 0.25 * lRow);
        mEFrozen = mEPinned.to(device);
        mEdge.kind = OpenEdge::Kind::Foot;
        mEdge.center = g.center;
        mEdge.radius = g.radius;
        mVolumeAboutCenter = true;
    } else if (kind == ShapeKind::Star) {
        // The frame's points lie on it and the lattice's at least half a lattice constant
        // inside, so a quarter row pins exactly the frame.
        const FilmShape& star = s.shape;
        mEPinned = frameMask(mE, star, 0.25 * eRow);
        mLPinned = frameMask(mL, star, 0.25 * lRow);
        const std::vector<Vec3d> corners = starFrameCorners(star);
        {
            // A tip's 36 degree wedge and its two images leave most of a point's support empty:
            // the points within h of a tip keep their place, like the frame's.
            const std::vector<Vec3f> P = mE.buffer<Attr::Position>().toHost();
            std::vector<uint8_t> m = mEPinned.toHost();
            for (size_t i = 0; i < P.size(); ++i)
                for (size_t k = 0; k < corners.size(); k += 2)
                    if (length(Vec3d{P[i].x, P[i].y, P[i].z} - corners[k]) < mH) m[i] = 1;
            mEFrozen = core::Buffer<uint8_t>::fromHost(device, m);
        }
        // The wire: L is kept inside it, and images are taken across it.
        mEdge.kind = OpenEdge::Kind::Frame;
        mEdge.center = g.center;
        for (int k = 0; k < OpenEdge::kCorners; ++k) {
            mEdge.x[k] = static_cast<float>(corners[static_cast<size_t>(k)].x - g.center.x);
            mEdge.y[k] = static_cast<float>(corners[static_cast<size_t>(k)].y - g.center.y);
        }
    }
    mWeightSums = core::Buffer<float>(device, mL.size());
    mEVolume = core::Buffer<float>(device, ne);
    mESplatThickness = core::Buffer<float>(device, ne);
    mEConcentration = core::Buffer<float>(device, ne);
    mGammaSolved = core::Buffer<double>(device, ne);
    mVn = core::Buffer<float>(device, ne);
    mVnSmooth = core::Buffer<float>(device, ne);
    mVnStart = core::Buffer<float>(device, ne);
    mVnMove = core::Buffer<float>(device, ne);
    const int64_t nc = mP.capillaryImplicit && mP.capillaryCorrector ? ne : 0;
    mVnStar = core::Buffer<float>(device, nc);
    mECoverage = core::Buffer<float>(device, ne);
    mCorrectorH = core::Buffer<float>(device, nc);
    mCorrectorV = core::Buffer<float>(device, nc);
    mCorrectorP = core::Buffer<Vec3f>(device, nc);
    mCorrectorN = core::Buffer<Vec3f>(device, nc);
    mEDivergence = core::Buffer<float>(device, ne);
    mInvMass = core::Buffer<float>(device, ne);
    mUt = core::Buffer<Vec3f>(device, ne);
    mScratch = core::Buffer<Vec3f>(device, ne);
    updateSurface();
    const int64_t bad = firstNonPositiveTension(device, mE, mEConcentration.data(), mP);
    if (bad >= 0) {
        std::ostringstream m;
        m << "film: the surface tension gamma0 - s Rbar T Gamma is not positive at the start (E "
             "particle id "
          << bad << "): lower the temperature (" << mP.ambientTemperature
          << " K at the reference point), the "
          << "concentration (" << s.concentration << " mol/m^2) or marangoniScale ("
          << mP.marangoniScale << ")";
        throw InputError(m.str());
    }
    if (s.closed) {
        mGasVolume = enclosedVolume(device, mE.span<Attr::Position>(), mE.span<Attr::Normal>(),
                                    mE.span<Attr::Area>(), mVolumeAboutCenter ? &mCenter : nullptr);
        double excess = s.initialExcessPressure;
        if (std::isnan(excess)) {
            const FilmDiagnostics d = diagnostics();
            const double rEq = std::cbrt(3.0 * mGasVolume * (mVolumeAboutCenter ? 2.0 : 1.0) /
                                         (4.0 * std::numbers::pi));
            excess = 4.0 * d.meanSurfaceTension / rEq;
        }
        mGasConstant = (mP.ambientPressure + excess) * mGasVolume;
    }
}

}  // namespace rime::film
