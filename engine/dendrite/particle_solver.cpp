// Compiled by nvcc in CUDA builds (every dendrite/*.cpp is an XPU source).
#include "dendrite/particle_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/log.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "dendrite/grid_stencil.h"
#include "dendrite/physics.h"
#include "film/geometry.h"
#include "film/kernel.h"
#include "film/operators.h"

namespace rime::dendrite {

using core::Vec3d;
using core::Vec3f;

namespace {

constexpr double kZetaLow = -0.5, kZetaHigh = 1.5;  // the grid guard's bounds
constexpr int kMaxReductions = 10;

// Counter keys of the set-up draws; substeps (the noise's third key) never reach them.
constexpr uint64_t kJitterKey = ~uint64_t{0} - 10;
constexpr uint64_t kFrameKey = ~uint64_t{0} - 11;
constexpr uint64_t kOriNoiseKey = ~uint64_t{0} - 12;

void validate(const ParticleSetup& s) {
    auto fail = [](const std::string& what) { throw InputError("dendrite particles: " + what); };
    if (s.nx < 3 || s.ny < 3) fail("the patch needs at least 3 × 3 particles");
    if (!(s.spacing > 0) || !std::isfinite(s.spacing)) fail("spacing must be positive");
    if (!(s.jitter >= 0 && s.jitter < 0.5)) fail("jitter must be in [0, 0.5)");
    if (!(s.supportFactor >= 2 && s.supportFactor <= 6)) fail("support factor must be in [2, 6]");
    const Physics& p = s.physics;
    if (p.j < 1 || p.j > 32) fail("j must be in [1, 32]");
    if (!(p.mZeta > 0)) fail("M_zeta must be positive");
    if (!(p.a >= 0) || !(p.mOri >= 0)) fail("a and M_ori must be >= 0");
    if (!(p.epsBar > 0)) fail("eps_bar must be positive");
    if (!(p.alpha > 0 && p.alpha < 1)) fail("alpha must be in (0, 1)");
    if (!(p.beta > 0)) fail("beta must be positive");
    if (!(s.safety > 0 && s.safety <= 1)) fail("safety must be in (0, 1]");
    if (s.guardInterval < 1) fail("guard interval must be >= 1");
    const Thermal& t = s.thermal;
    if (t.xMin == Boundary::Cold || t.xMax == Boundary::Cold || t.yMin == Boundary::Cold ||
        t.yMax == Boundary::Cold)
        fail("cold sides are not supported on particles (the patch edge is insulated)");
    if (s.orientation.kind == OrientationKind::Field)
        fail("a per-cell orientation field is not supported on particles");
    if (s.orientation.noiseScale > 0)
        fail("smooth (noise_scale) orientation disorder is not supported on particles");
    if (static_cast<int64_t>(s.nx) * s.ny > 0xFFFFFFFFll) fail("too many particles");
}

double planeOrientation(const ParticleSetup& s, double x, double y) {
    const OrientationSpec& o = s.orientation;
    const double r = std::hypot(x - o.cx, y - o.cy);
    switch (o.kind) {
        case OrientationKind::SpiralLog:
            return o.angle + o.k * std::log(std::max(r, 0.5 * s.spacing) / s.spacing);
        case OrientationKind::SpiralLinear: return o.angle + o.k * r;
        default: return o.angle;
    }
}

}  // namespace

namespace particle_kernels {

// The angle of B's t1 in A's frame: B's stored angle plus this is B's angle in A's frame.
// t1_B is projected onto A's tangent plane (on a curved film the frames are not coplanar).
RIME_XPU_INLINE double frameTurn(const Vec3f& t1a, const Vec3f& t2a, const Vec3f& t1b) {
    return atan2(static_cast<double>(dot(t1b, t2a)), static_cast<double>(dot(t1b, t1a)));
}

// max_A Σ_B a_B |∇W̄| (× 2/r for the Laplacian's weights).
double rowMax(core::Device device, const film::OperatorContext c, bool lap) {
    return core::Reduce(
        device, c.targetCount, 0.0,
        RIME_XPU_LAMBDA(int64_t i)->double {
            double s = 0.0;
            c.forEachPair(i, [&](uint32_t b, const Vec3f& gw, float r3) {
                const double g = static_cast<double>(c.source.area[b]) * length(gw);
                s += lap ? 2.0 * g / r3 : g;
            });
            return s;
        },
        RIME_XPU_LAMBDA(double x, double y)->double { return x > y ? x : y; });
}

ParticleOperatorBounds measureBounds(core::Device device, const film::OperatorContext& c) {
    return {rowMax(device, c, true), rowMax(device, c, false)};
}

struct PhaseFields {
    const double* zeta;
    const double* T;
    const double* ori;
    const int64_t* id;
    const Vec3f* t1;
    double* e2;
    Vec3d* flux;
    double* oriNorm;  // null when J = 0
    double *zetaNext, *TNext;
};

// |∇θ_ori| at A with neighbours' angles rotated into A's frame and wrapped modulo 2π/j.
RIME_XPU_INLINE Vec3d orientationGradient(const film::OperatorContext& c, int64_t i,
                                          const double* ori, const Vec3f* t1, int j) {
    const Vec3f t1a = t1[i], t2a = cross(c.targetN[i], t1a);
    const double oa = ori[i];
    Vec3d g{};
    c.forEachPair(i, [&](uint32_t b, const Vec3f& gw, float) {
        const double d = wrapOrientation(ori[b] + frameTurn(t1a, t2a, t1[b]) - oa, j);
        const double s = static_cast<double>(c.source.area[b]) * d;
        g += Vec3d{gw.x * s, gw.y * s, gw.z * s};
    });
    return g;
}

void phaseSubstep(core::Device device, const film::OperatorContext c, Physics p, Thermal th,
                  uint64_t seed, uint64_t step, double dt, PhaseFields f) {
    const int64_t n = c.targetCount;
    // Pass 1: ∇ζ by eq. (12), its direction in the particle's own frame, ε and ε_θ there, and
    // the two fluxes the divergence needs: ε² (per particle, averaged per pair below) and the
    // cross terms' εε_θ N × ∇ζ (on the plane: (−∂yζ, ∂xζ), the grid's (−P, Q)).
    core::ParallelFor(device, n, RIME_XPU_LAMBDA(int64_t i) {
        const Vec3d g = film::gradientAt<double>(c, i, f.zeta[i], f.zeta);
        const Vec3f nf = c.targetN[i], t1f = f.t1[i], t2f = cross(nf, t1f);
        const Vec3d na{nf.x, nf.y, nf.z};
        const double gu = g.x * t1f.x + g.y * t1f.y + g.z * t1f.z;
        const double gv = g.x * t2f.x + g.y * t2f.y + g.z * t2f.z;
        const double tj = p.j * f.ori[i];
        const Anisotropy an = anisotropy(p, gu, gv, cos(tj), sin(tj));
        f.e2[i] = an.eps * an.eps;
        f.flux[i] = cross(na, g) * (an.eps * an.epsDeriv);
        if (f.oriNorm) f.oriNorm[i] = length(orientationGradient(c, i, f.ori, f.t1, p.j));
    });
    // Pass 2: ∇·(ε²∇ζ) as eq. (12)'s Laplacian with ε² averaged per pair (the grid's face
    // average: a compact stencil, no odd-even decoupling), the cross terms by eq. (12)'s
    // divergence of the flux, ∇²T by eq. (12)'s Laplacian.
    core::ParallelFor(device, n, RIME_XPU_LAMBDA(int64_t i) {
        const double zc = f.zeta[i], ec = f.e2[i];
        double div = 0.0;
        c.forEachPair(i, [&](uint32_t b, const Vec3f& gw, float r3) {
            const double w = static_cast<double>(c.source.area[b] * 2.0f * length(gw) / r3);
            div += w * 0.5 * (ec + f.e2[b]) * (f.zeta[b] - zc);
        });
        div += film::divergenceAt<double>(c, i, f.flux[i], f.flux);
        const double chi =
            p.noise != 0
                ? core::CounterRng(seed, static_cast<uint64_t>(f.id[i]), step).nextDouble() - 0.5
                : 0.0;
        const double gradOri = f.oriNorm ? f.oriNorm[i] : 0.0;
        const double zn = zc + dt * phaseRate(p, div, phaseReaction(p, zc, f.T[i], gradOri, chi));
        f.zetaNext[i] = zn;
        const double lapT = film::laplacianAt<double>(c, i, f.T[i], f.T);
        f.TNext[i] = f.T[i] + dt * (p.a * lapT + newtonCooling(th, f.T[i])) + p.K * (zn - zc);
    });
}

// One explicit θ_ori step with ζ held: M_ori [J ∇·(p(ζ)∇θ/|∇θ|_β) (+ εε_θ|∇ζ|²)], the TV
// divergence in the Laplacian's pair form with p and |∇θ|_β averaged per pair and the
// neighbour's angle rotated into A's frame and wrapped (the grid's tvDivergence).
void orientationSubstep(core::Device device, const film::OperatorContext c, Physics p, double dt,
                        const double* zeta, const double* ori, const Vec3f* t1, double* oriNorm,
                        double* torque, double* oriNext) {
    const int64_t n = c.targetCount;
    core::ParallelFor(device, n, RIME_XPU_LAMBDA(int64_t i) {
        if (oriNorm) oriNorm[i] = length(orientationGradient(c, i, ori, t1, p.j));
        if (torque) {
            const Vec3d g = film::gradientAt<double>(c, i, zeta[i], zeta);
            const Vec3f t1f = t1[i], t2f = cross(c.targetN[i], t1f);
            const double gu = g.x * t1f.x + g.y * t1f.y + g.z * t1f.z;
            const double gv = g.x * t2f.x + g.y * t2f.y + g.z * t2f.z;
            const double tj = p.j * ori[i];
            torque[i] = orientationTorque(anisotropy(p, gu, gv, cos(tj), sin(tj)), gu, gv);
        }
    });
    core::ParallelFor(device, n, RIME_XPU_LAMBDA(int64_t i) {
        double tv = 0.0;
        if (oriNorm) {
            const Vec3f t1a = t1[i], t2a = cross(c.targetN[i], t1a);
            const double oa = ori[i], pa = solidWeight(zeta[i]);
            const double na = regularisedNorm(oriNorm[i], 0.0, p.beta);
            c.forEachPair(i, [&](uint32_t b, const Vec3f& gw, float r3) {
                const double w = static_cast<double>(c.source.area[b] * 2.0f * length(gw) / r3);
                const double d = wrapOrientation(ori[b] + frameTurn(t1a, t2a, t1[b]) - oa, p.j);
                const double pf = 0.5 * (pa + solidWeight(zeta[b]));
                const double nf = 0.5 * (na + regularisedNorm(oriNorm[b], 0.0, p.beta));
                tv += w * pf * d / nf;
            });
            tv *= p.J;
        }
        oriNext[i] = ori[i] + dt * p.mOri * (tv + (torque ? torque[i] : 0.0));
    });
}

int64_t countOutOfBounds(core::Device device, int64_t n, const double* zeta, const double* T,
                         const double* ori, double tBound) {
    return core::Reduce(
        device, n, int64_t{0},
        RIME_XPU_LAMBDA(int64_t c)->int64_t {
            const double z = zeta[c], t = T[c], o = ori[c];
            const bool ok = z >= kZetaLow && z <= kZetaHigh && t >= -tBound && t <= tBound &&
                            o - o == 0.0;
            return ok ? 0 : 1;
        },
        RIME_XPU_LAMBDA(int64_t x, int64_t y)->int64_t { return x + y; });
}

void shepard(core::Device device, const film::Neighborhood& nb, const Vec3f* targets,
             const Vec3f* P, const double* zeta, float h, double* out) {
    const film::NeighborView v = nb.view();
    core::ParallelFor(device, v.targetCount, RIME_XPU_LAMBDA(int64_t i) {
        double sw = 0.0, sz = 0.0;
        for (uint64_t k = v.begin(i); k < v.end(i); ++k) {
            const uint32_t b = v.indices[k];
            const double w = film::QuinticKernel::w2(length(targets[i] - P[b]), h);
            sw += w;
            sz += w * zeta[b];
        }
        out[i] = sw > 0.0 ? sz / sw : 0.0;
    });
}

}  // namespace particle_kernels

StabilityLimits particleStabilityLimits(const Physics& p, const Thermal& t,
                                        const ParticleOperatorBounds& b, double spacing,
                                        bool evolveOrientation) {
    (void)spacing;  // Λ and Γ carry the spacing (Λ ∝ 1/spacing², Γ ∝ 1/spacing)
    const double inf = std::numeric_limits<double>::infinity();
    const double ad = std::abs(p.delta);
    const double e2max = p.epsBar * p.epsBar * (1 + ad) * (1 + ad);
    const double crossMax = p.epsBar * p.epsBar * (1 + ad) * ad * p.j;  // |εε_θ|
    // A pair-form operator Σ_B c_AB k_AB (q_B − q_A) has Gershgorin radius 2 k_max Σ_B c_AB; the
    // cross terms are eq. (12)'s divergence of eq. (12)'s gradient, each of row weight ≤ 2Γ.
    const double lamPhase = p.mZeta * (2.0 * e2max * b.lapRow + 4.0 * crossMax * b.gradRow * b.gradRow);
    // Wrapped differences are ≤ π/j, so |∇θ_ori| ≤ Γ π/j.
    const double gradOriMax = b.gradRow * kPi / p.j;
    const double m = 0.5 * std::abs(p.alpha) + 0.5 * std::abs(p.noise) +
                     6.0 * std::abs(p.J) * gradOriMax;
    StabilityLimits s;
    s.phase = 2.0 / (lamPhase + p.mZeta * (0.75 + m));
    s.thermal = 2.0 / (2.0 * p.a * b.lapRow + t.coolingRate);
    s.orientation = inf;
    if (evolveOrientation) {
        const double dOri = p.mOri * std::abs(p.J) / p.beta;
        // |∇ζ| ≤ Γ for ζ differences ≤ 1.
        const double rOri = p.torque ? p.mOri * p.epsBar * p.epsBar * (1 + ad) * ad * p.j * p.j *
                                           b.gradRow * b.gradRow
                                     : 0.0;
        const double denom = 2.0 * dOri * b.lapRow + rOri;
        s.orientation = denom > 0 ? 2.0 / denom : inf;
    }
    return s;
}

ParticleSolver::ParticleSolver(core::Device device, ParticleSetup setup)
    : mDevice(device), mSetup(std::move(setup)), mSet(film::SetKind::M, device), mGrid(device) {
    validate(mSetup);
    const Physics& p = mSetup.physics;
    const int nx = mSetup.nx, ny = mSetup.ny;
    const int64_t n = static_cast<int64_t>(nx) * ny;
    const double h = mSetup.spacing;

    std::vector<Vec3f> P(static_cast<size_t>(n)), N(static_cast<size_t>(n), Vec3f{0, 0, 1}),
        T1(static_cast<size_t>(n));
    std::vector<int64_t> id(static_cast<size_t>(n));
    std::vector<double> zeta(static_cast<size_t>(n), 0.0),
        T(static_cast<size_t>(n), mSetup.thermal.initialTemperature), ori(static_cast<size_t>(n));
    for (int64_t k = 0; k < n; ++k) {
        const int i = static_cast<int>(k % nx), j = static_cast<int>(k / nx);
        core::CounterRng rng(mSetup.seed, static_cast<uint64_t>(k), kJitterKey);
        const double x = cellCoord(i, nx, h) + mSetup.jitter * h * (2.0 * rng.nextDouble() - 1.0);
        const double y = cellCoord(j, ny, h) + mSetup.jitter * h * (2.0 * rng.nextDouble() - 1.0);
        const size_t c = static_cast<size_t>(k);
        P[c] = Vec3f{static_cast<float>(x), static_cast<float>(y), 0.0f};
        const double frame =
            mSetup.randomFrames
                ? 2.0 * kPi * core::CounterRng(mSetup.seed, static_cast<uint64_t>(k), kFrameKey).nextDouble()
                : 0.0;
        T1[c] = Vec3f{static_cast<float>(std::cos(frame)), static_cast<float>(std::sin(frame)), 0.0f};
        id[c] = k;
        bool solid = false;
        for (const Seed& s : mSetup.seeds)
            if ((x - s.x) * (x - s.x) + (y - s.y) * (y - s.y) < s.radius * s.radius) solid = true;
        zeta[c] = solid ? 1.0 : 0.0;
        double o = planeOrientation(mSetup, x, y);
        if (!solid && mSetup.orientation.noise != 0)
            o += mSetup.orientation.noise *
                 (core::CounterRng(mSetup.seed, static_cast<uint64_t>(k), kOriNoiseKey).nextDouble() - 0.5);
        // Stored in the particle's own frame: the angle from its t1, which is measured from
        // float t1 so that frameTurn() sees exactly the frame that was used here.
        ori[c] = o - std::atan2(static_cast<double>(T1[c].y), static_cast<double>(T1[c].x));
    }
    mSet.resize(n);
    mSet.zero();
    mSet.buffer<film::Attr::Position>().copyFromHost(P);
    mSet.buffer<film::Attr::Normal>().copyFromHost(N);
    mSet.buffer<film::Attr::Tangent>().copyFromHost(T1);

    const float radius = static_cast<float>(mSetup.supportFactor * h);
    mGrid.build(mSet.span<film::Attr::Position>(), radius);
    mSelf = film::findNeighbors(mGrid, mSet.span<film::Attr::Position>(), radius);
    film::computeAreas(device, mSet.span<film::Attr::Position>(), mSet.span<film::Attr::Normal>(),
                       mSelf, mSet.span<film::Attr::Area>());
    mBounds = particle_kernels::measureBounds(device, film::selfContext(mSet, mSelf));

    mEvolveOri = p.mOri > 0 && (p.J != 0 || (p.torque && p.delta != 0));
    mLimits = particleStabilityLimits(p, mSetup.thermal, mBounds, h, mEvolveOri);
    mDt = mSetup.timeStep > 0 ? mSetup.timeStep : mSetup.safety * mLimits.limit();
    if (mSetup.timeStep > mLimits.limit())
        core::logWarning("dendrite particles: time_step ", mSetup.timeStep,
                         " exceeds the stability limit ", mLimits.limit(),
                         mSetup.guard ? "; the guard will reduce it if needed" : " and the guard is off");

    mId = core::Buffer<int64_t>::fromHost(device, id);
    mZeta = core::Buffer<double>::fromHost(device, zeta);
    mT = core::Buffer<double>::fromHost(device, T);
    mOri = core::Buffer<double>::fromHost(device, ori);
    mZetaNext = core::Buffer<double>(device, n);
    mTNext = core::Buffer<double>(device, n);
    mE2 = core::Buffer<double>(device, n);
    mFlux = core::Buffer<Vec3d>(device, n);
    if (mEvolveOri) {
        mOriNext = core::Buffer<double>(device, n);
        if (p.torque) mTorque = core::Buffer<double>(device, n);
    }
    if (p.J != 0) mOriNorm = core::Buffer<double>(device, n);
    const Thermal& th = mSetup.thermal;
    mTBound = temperatureBound(p, th);
}

void ParticleSolver::substep(double dt) {
    const particle_kernels::PhaseFields f{mZeta.data(), mT.data(),    mOri.data(),
                                mId.data(),   mSet.data<film::Attr::Tangent>(),
                                mE2.data(),   mFlux.data(),
                                mSetup.physics.J != 0 ? mOriNorm.data() : nullptr,
                                mZetaNext.data(), mTNext.data()};
    particle_kernels::phaseSubstep(mDevice, film::selfContext(mSet, mSelf), mSetup.physics, mSetup.thermal,
                         mSetup.seed, mStep, dt, f);
    std::swap(mZeta, mZetaNext);
    std::swap(mT, mTNext);
    if (mEvolveOri) orientationStep(dt);
}

// Sub-cycled like the grid's, for the same reason (a large M_ori·J would cut every substep).
void ParticleSolver::orientationStep(double dt) {
    const double limit = mSetup.safety * mLimits.orientation;
    const double count = std::ceil(dt / limit * (1.0 - 1e-12));
    mOriSubcycles = std::max(1, static_cast<int>(std::min(count, 1e6)));
    const double h = dt / mOriSubcycles;
    const Physics& p = mSetup.physics;
    const film::OperatorContext c = film::selfContext(mSet, mSelf);
    for (int k = 0; k < mOriSubcycles; ++k) {
        particle_kernels::orientationSubstep(mDevice, c, p, h, mZeta.data(), mOri.data(),
                                   mSet.data<film::Attr::Tangent>(),
                                   p.J != 0 ? mOriNorm.data() : nullptr,
                                   p.torque ? mTorque.data() : nullptr, mOriNext.data());
        std::swap(mOri, mOriNext);
    }
}

bool ParticleSolver::withinBounds() const {
    return particle_kernels::countOutOfBounds(mDevice, mZeta.size(), mZeta.data(), mT.data(), mOri.data(),
                                    mTBound) == 0;
}

void ParticleSolver::advanceTo(double target, const core::Interrupter* interrupter) {
    if (target < mTime) throw Error("dendrite particles: cannot step back in time");
    while (mTime < target) {
        const double start = mTime;
        const double remaining = target - start;
        const double count = std::ceil(remaining / mDt * (1.0 - 1e-12));
        const int64_t nSub = std::max<int64_t>(1, static_cast<int64_t>(count));
        const double dt = remaining / static_cast<double>(nSub);
        const int64_t chunk = std::min<int64_t>(nSub, mSetup.guardInterval);
        const uint64_t stepSave = mStep;
        if (mSetup.guard) {
            mZetaSave = mZeta.to(mDevice);
            mTSave = mT.to(mDevice);
            mOriSave = mOri.to(mDevice);
        }
        for (int64_t k = 0; k < chunk; ++k) {
            substep(dt);
            ++mStep;
        }
        mTime = chunk == nSub ? target : start + dt * static_cast<double>(chunk);
        if (mSetup.guard && !withinBounds()) {
            mZeta = mZetaSave.to(mDevice);
            mT = mTSave.to(mDevice);
            mOri = mOriSave.to(mDevice);
            mTime = start;
            mStep = stepSave;
            if (++mReductions > kMaxReductions)
                throw Error("dendrite particles: the fields became non-finite or left their "
                            "bounds (zeta in [-0.5, 1.5], |T| <= " + std::to_string(mTBound) +
                            ") at t = " + std::to_string(start) + " even with the substep cut "
                            "to " + std::to_string(dt) + " s (stability limit " +
                            std::to_string(mLimits.limit()) + " s); check time_step and the "
                            "physics parameters");
            mDt = 0.5 * dt;
            core::logWarning("dendrite particles: unstable at t = ", start, "; substep halved to ",
                             mDt, " s (stability limit ", mLimits.limit(), " s)");
        }
        if (interrupter) interrupter->poll();
    }
}

ParticleFields ParticleSolver::fields() const {
    ParticleFields f;
    f.position = mSet.buffer<film::Attr::Position>().toHost();
    f.zeta = mZeta.toHost();
    f.T = mT.toHost();
    f.orientation = mOri.toHost();
    const std::vector<Vec3f> t1 = mSet.buffer<film::Attr::Tangent>().toHost();
    f.frameAngle.resize(t1.size());
    for (size_t k = 0; k < t1.size(); ++k)
        f.frameAngle[k] = std::atan2(static_cast<double>(t1[k].y), static_cast<double>(t1[k].x));
    return f;
}

double ParticleSolver::enthalpySum() const {
    const std::vector<double> zeta = mZeta.toHost(), T = mT.toHost();
    const std::vector<float> area = mSet.buffer<film::Attr::Area>().toHost();
    const double K = mSetup.physics.K;
    double sum = 0.0;
    for (size_t c = 0; c < zeta.size(); ++c) sum += static_cast<double>(area[c]) * (T[c] - K * zeta[c]);
    return sum;
}

PhaseImage ParticleSolver::resample(int nx, int ny, double dx) const {
    if (nx < 1 || ny < 1 || !(dx > 0)) throw InputError("dendrite particles: bad resample grid");
    std::vector<Vec3f> pts(static_cast<size_t>(nx) * static_cast<size_t>(ny));
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            pts[static_cast<size_t>(i) + static_cast<size_t>(nx) * j] =
                Vec3f{static_cast<float>(cellCoord(i, nx, dx)), static_cast<float>(cellCoord(j, ny, dx)), 0.0f};
    const core::Buffer<Vec3f> targets = core::Buffer<Vec3f>::fromHost(mDevice, pts);
    const film::Neighborhood nb = film::findNeighbors(mGrid, targets.span(), mSelf.radius);
    core::Buffer<double> out(mDevice, targets.size());
    particle_kernels::shepard(mDevice, nb, targets.data(), mSet.data<film::Attr::Position>(), mZeta.data(),
                    mSelf.radius, out.data());
    PhaseImage img;
    img.nx = nx;
    img.ny = ny;
    img.dx = dx;
    img.x0 = cellCoord(0, nx, dx);
    img.y0 = cellCoord(0, ny, dx);
    img.zeta = out.toHost();
    return img;
}

}  // namespace rime::dendrite
