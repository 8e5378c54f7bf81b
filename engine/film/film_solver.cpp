// Compiled by nvcc in CUDA builds (every film/*.cpp is an XPU source). Kernels live in free
// functions (nvcc allows no extended lambda in a constructor or a private member function).
#include "film/film_solver.h"
#include "film/lagrangian_spreading.h"

#include <algorithm>
#include <limits>
#include <cstddef>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <vector>

#include "core/concurrent.h"
#include "core/error.h"
#include "core/log.h"
#include "core/parallel.h"
#include "core/reduce_ops.h"
#include "film/stability_guard.h"
#include "film/thickness_temperature.h"
#include "surface/apic_splat.h"
#include "film/capillary_implicit.h"
#include "surface/geometry.h"
#include "surface/kernel.h"
#include "film/normal_forces.h"
#include "surface/operators.h"
#include "surface/projection.h"
#include "film/redistribute.h"
#include "surface/sampling.h"
#include "film/shapes.h"
#include "linalg/small_linalg.h"
#include "surface/spatial_order.h"
#include "film/tangential.h"
#include "surface/transfer.h"

namespace rime::film {

using linalg::KrylovResult;
using linalg::orthonormalBasis;
using surface::Attr;
using surface::computeAreas;
using surface::curvatureJacobian;
using surface::findNeighbors;
using surface::gatherApic;
using surface::interpolateShepard;
using surface::Neighborhood;
using surface::NeighborQuery;
using surface::NeighborView;
using surface::OpenEdge;
using surface::PairTable;
using surface::ParticleSet;
using surface::projectOntoSurface;
using surface::QuinticKernel;
using surface::sampleFibonacciEllipsoid;
using surface::sampleFibonacciSphere;
using surface::selfContext;
using surface::SetKind;
using surface::settleDeferred;
using surface::ShepardField;
using surface::sortAlongMortonCurve;
using surface::splatConservative;
using surface::splatMomentumApic;
using surface::surfaceDivergence;
using surface::transferWeightSums;
using surface::updateGeometry;
using surface::WireImages;

using core::Vec3d;
using core::Vec3f;

namespace film_solver_kernels {

using core::MaxD;
using core::SumD;

// E's fields from the transfers: the velocity = its normal part (E's own state) + the
// tangential part of the splatted momentum / splatted volume (both with the same weights, so
// the ratio is right at open edges too); splatThickness = splatted volume / E area.
void finishSplat(core::Device d, ParticleSet& e, const float* V, const Vec3f* mom,
                 float* splatThickness) {
    const Vec3f* N = e.data<Attr::Normal>();
    const float* A = e.data<Attr::Area>();
    Vec3f* v = e.data<Attr::Velocity>();
    core::ParallelFor(
        d, e.size(), RIME_XPU_LAMBDA(int64_t i) {
            splatThickness[i] = V[i] / A[i];
            const Vec3f n = N[i];
            Vec3f u = V[i] > 0.0f ? mom[i] * (1.0f / V[i]) : Vec3f{};
            u -= n * dot(u, n);
            v[i] = n * dot(v[i], n) + u;
        });
}

// out = N vn + ut.
void composeVelocityInto(core::Device d, const ParticleSet& e, const float* vn, const Vec3f* ut,
                         Vec3f* out) {
    const Vec3f* N = e.data<Attr::Normal>();
    core::ParallelFor(
        d, e.size(), RIME_XPU_LAMBDA(int64_t i) { out[i] = N[i] * vn[i] + ut[i]; });
}

void composeVelocity(core::Device d, ParticleSet& e, const float* vn, const Vec3f* ut) {
    composeVelocityInto(d, e, vn, ut, e.data<Attr::Velocity>());
}

// E moves with its normal velocity plus the tangential part of *drift (resident on d: the
// film's mean velocity for a free bubble; null: 0).
void advectE(core::Device d, ParticleSet& e, const float* vn, const Vec3f* driftAt, double dt) {
    Vec3f* x = e.data<Attr::Position>();
    const Vec3f* N = e.data<Attr::Normal>();
    const float fdt = static_cast<float>(dt);
    core::ParallelFor(
        d, e.size(), RIME_XPU_LAMBDA(int64_t i) {
            const Vec3f n = N[i];
            const Vec3f drift = driftAt ? *driftAt : Vec3f{};
            x[i] += (n * vn[i] + drift - n * dot(drift, n)) * fdt;
        });
}

// max of a[i] and of -a[i] over i (the range of a field).
double maxFloat(core::Device d, const float* a, int64_t n, double sign) {
    return core::Reduce(
        d, n, -std::numeric_limits<double>::infinity(),
        RIME_XPU_LAMBDA(int64_t i)->double { return sign * a[i]; }, core::MaxD{});
}

double sumFloat(core::Device d, const float* a, int64_t n) {
    return core::Reduce(
        d, n, 0.0, RIME_XPU_LAMBDA(int64_t i)->double { return a[i]; }, SumD{});
}

// Sum of the area and the area-weighted velocity: four sums in one pass (each component folds
// in Reduce's order, so the bits of four separate sums) and one wait for the device.
struct AreaMoment {
    double area = 0, x = 0, y = 0, z = 0;
};
struct SumAreaMoment {
    RIME_XPU_INLINE AreaMoment operator()(const AreaMoment& a, const AreaMoment& b) const {
        return {a.area + b.area, a.x + b.x, a.y + b.y, a.z + b.z};
    }
};

// The area-weighted mean of a field on E minus `offset` (double, fixed order), left on the
// device at *out.
void areaMeanInto(core::Device d, const ParticleSet& e, const Vec3f* field, Vec3f offset,
                  Vec3f* out) {
    const float* A = e.data<Attr::Area>();
    core::ReduceThen(
        d, e.size(), AreaMoment{},
        RIME_XPU_LAMBDA(int64_t i)->AreaMoment {
            const double a = A[i];
            return {a, a * field[i].x, a * field[i].y, a * field[i].z};
        },
        SumAreaMoment{},
        RIME_XPU_LAMBDA(AreaMoment m) {
            *out = {static_cast<float>(m.x / m.area - offset.x),
                    static_cast<float>(m.y / m.area - offset.y),
                    static_cast<float>(m.z / m.area - offset.z)};
        });
}

// E's mean velocity: advectE reads it on the device, so nothing waits.
void meanVelocityInto(core::Device d, const ParticleSet& e, Vec3f* out) {
    areaMeanInto(d, e, e.data<Attr::Velocity>(), Vec3f{}, out);
}

// E's area-weighted centroid minus `center`.
void centroidShiftInto(core::Device d, const ParticleSet& e, Vec3f center, Vec3f* out) {
    areaMeanInto(d, e, e.data<Attr::Position>(), center, out);
}

void advectL(core::Device d, ParticleSet& l, double dt) {
    Vec3f* x = l.data<Attr::Position>();
    const Vec3f* v = l.data<Attr::Velocity>();
    const float fdt = static_cast<float>(dt);
    core::ParallelFor(
        d, l.size(), RIME_XPU_LAMBDA(int64_t i) { x[i] += v[i] * fdt; });
}

// max |v|, left on the device at *out (no wait).
void maxSpeedInto(core::Device d, const Vec3f* v, int64_t n, double* out) {
    core::ReduceInto(
        d, n, 0.0, RIME_XPU_LAMBDA(int64_t i)->double { return length(v[i]); }, MaxD{}, out);
}

double peakSpeed(core::Device d, const Vec3f* v, int64_t n) {
    return core::readBack<double>(d, [&](double* out) { maxSpeedInto(d, v, n, out); });
}

// The step limits' three maxima: E's and L's speeds and E's capillary speed sqrt(2 gamma / m),
// in one pass over max(E, L) indices, left on the device. Maxima are exact in any order (MaxD
// keeps a NaN), so these are the values of three separate reductions, for one launch.
struct Speeds {
    double e = 0, l = 0, capillary = 0;
};
struct MaxSpeeds {
    RIME_XPU_INLINE Speeds operator()(const Speeds& a, const Speeds& b) const {
        const MaxD m;
        return {m(a.e, b.e), m(a.l, b.l), m(a.capillary, b.capillary)};
    }
};

void limitSpeedsInto(core::Device d, const ParticleSet& e, const ParticleSet& l, const float* conc,
                     FilmParams p, double* speedE, double* speedL, double* capillary) {
    const Vec3f* ve = e.data<Attr::Velocity>();
    const Vec3f* vl = l.data<Attr::Velocity>();
    const float* eta = e.data<Attr::Thickness>();
    const float* T = e.data<Attr::Temperature>();
    const int64_t ne = e.size(), nl = l.size();
    const double sR = p.marangoniScale * p.gasConstant, air = p.airDensity * p.airAddedMassLength;
    core::ReduceThen(
        d, ne > nl ? ne : nl, Speeds{},
        RIME_XPU_LAMBDA(int64_t i)->Speeds {
            Speeds s;
            if (i < ne) {
                s.e = length(ve[i]);
                const double g = surfaceTension(p.surfaceTension0, sR, T[i], conc[i]);
                const double m = p.density * eta[i] + air;
                s.capillary = g > 0.0 && m > 0.0 ? sqrt(2.0 * g / m) : 0.0;
            }
            if (i < nl) s.l = length(vl[i]);
            return s;
        },
        MaxSpeeds{},
        RIME_XPU_LAMBDA(const Speeds& s) {
            *speedE = s.e;
            *speedL = s.l;
            *capillary = s.capillary;
        });
}

// Area-weighted sums of gamma and H over E.
void surfaceMeans(core::Device d, const ParticleSet& e, const float* conc, FilmParams p,
                  double* gammaSum, double* hSum) {
    const float* A = e.data<Attr::Area>();
    const float* T = e.data<Attr::Temperature>();
    const float* H = e.data<Attr::MeanCurvature>();
    const double sR = p.marangoniScale * p.gasConstant, g0 = p.surfaceTension0;
    *gammaSum = core::Reduce(
        d, e.size(), 0.0,
        RIME_XPU_LAMBDA(int64_t i)->double { return A[i] * surfaceTension(g0, sR, T[i], conc[i]); },
        SumD{});
    *hSum = core::Reduce(
        d, e.size(), 0.0,
        RIME_XPU_LAMBDA(int64_t i)->double { return static_cast<double>(A[i]) * H[i]; }, SumD{});
}

// Zeroes v[i] where pinned[i].
void pinFloat(core::Device d, int64_t n, const uint8_t* pinned, float* v) {
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) {
            if (pinned[i]) v[i] = 0.0f;
        });
}
void pinVec(core::Device d, int64_t n, const uint8_t* pinned, Vec3f* v) {
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) {
            if (pinned[i]) v[i] = Vec3f{};
        });
}

// Puts the free L particles that crossed a star's wire frame back onto it: the nearest point of
// the outline in the frame's plane (z kept: at the wire the film is at z = center.z to within
// the projection's residual). L's gathered velocity vanishes at the wire (surface/open_edge.h),
// but the projection onto E's quadric can still carry a particle a little past it.
void keepInsideFrame(core::Device d, ParticleSet& l, const uint8_t* pinned, OpenEdge frame) {
    Vec3f* x = l.data<Attr::Position>();
    core::ParallelFor(
        d, l.size(), RIME_XPU_LAMBDA(int64_t i) {
            if (pinned && pinned[i]) return;
            if (frame.inside(x[i])) return;
            const Vec3f q = frame.nearest(x[i]);
            x[i].x = q.x;
            x[i].y = q.y;
        });
}

}  // namespace film_solver_kernels

void FilmSolver::rederiveSurface() {
    // Re-derive the neighbourhoods and transfers, but keep E's velocity as saved: updateSurface
    // recomposes it from its normal part and L's splat, which is idempotent only to rounding
    // (the splat's tangential part has a ~1e-9 normal component in float). Everything else it
    // derives is a function of the positions and L's fields, so the state is the saved one.
    core::Buffer<Vec3f> velocity = mE.buffer<Attr::Velocity>().to(mDevice);
    updateSurface();
    mE.buffer<Attr::Velocity>() = std::move(velocity);
}

void FilmSolver::updateSurface(bool deferLists) {
    const core::Device d = mDevice;
    const float h = static_cast<float>(mH);
    // The three lists depend on the positions alone: searched together, they cost one wait for
    // their sizes instead of three (deferred: none).
    core::concurrently(d, {[&] { mLGrid.build(mL.span<Attr::Position>(), h); },
                           [&] { mEGrid.build(mE.span<Attr::Position>(), h); }});
    // Searched side by side, queued longest first: E among L (~800 a row), L among E, E among E.
    const double slack = mSetup.listRoomSlack;
    const std::array<Neighborhood*, 3> out = listBatch();
    const NeighborQuery lists[] = {{&mLGrid, mE.span<Attr::Position>(), h, out[0], slack},
                                   {&mEGrid, mL.span<Attr::Position>(), h, out[1], slack},
                                   {&mEGrid, mE.span<Attr::Position>(), h, out[2], slack}};
    mListsPending = findNeighbors(lists, deferLists ? &mReadback.data()->lists : nullptr);
    mPhases.mark("neighbour lists");
    // E's geometry (E among E), the two splats and the Shepard averages (E among L) write
    // disjoint fields and read positions and L's fields: side by side, since each is a warp per
    // E row (1 200 rows fill a fraction of the GPU).
    core::Buffer<float> conc(d, mL.size());
    auto volumeAndMomentum = [&] {
        transferWeightSums(d, mL.span<Attr::Position>(), mE.span<Attr::Position>(), mLToE,
                           mWeightSums.span());
        core::concurrently(d, {[&] {
                                   splatConservative(d, mE.span<Attr::Position>(),
                                                     mL.span<Attr::Position>(), mEToL,
                                                     mWeightSums.span(), mL.span<Attr::Volume>(),
                                                     mEVolume.span());
                               },
                               [&] {
                                   splatMomentumApic(d, mE, mL, mEToL, mWeightSums.span(),
                                                     mScratch.span(), mP.affineSplat);
                               }});
        mPhases.mark("L -> E splat");
    };
    auto shepard = [&] {
        // Concentrations on E are Shepard averages of L's (exact for constants also at open edges,
        // where the density areas and the normalised splat disagree; docs/design/film.md).
        lConcentration(d, mL, conc.data());
        const ShepardField fields[] = {
            {conc.span(), static_cast<float>(mSetup.concentration), mEConcentration.span()},
            {mL.span<Attr::Thickness>(), 0.0f, mE.span<Attr::Thickness>()},
            {mL.span<Attr::Temperature>(), static_cast<float>(mP.ambientTemperature),
             mE.span<Attr::Temperature>()},
        };
        interpolateShepard(d, mE.span<Attr::Position>(), mL.span<Attr::Position>(), mEToL, fields,
                           3);
        mPhases.mark("L -> E Shepard averages");
    };
    // With the geometry, what the next substep's solves read of it (their first kernels then
    // need nothing the host must queue at the substep's start).
    auto geometry = [&] {
        updateGeometry(mE, mESelf);
        if (mEdge.kind != OpenEdge::Kind::None) {
            if (mEMirrorArea.size() != mE.size()) mEMirrorArea = core::Buffer<float>(d, mE.size());
            surface::mirroredAreas(d, mE.span<Attr::Position>(), mE.span<Attr::Normal>(), mESelf,
                                   mEdge, mEMirrorArea.span());
        }
        mPhases.mark("E geometry");
        core::concurrently(
            d, {[&] { mEPairs = PairTable(d, selfContext(mE, mESelf)); },
                [&] {
                    if (!mP.capillaryImplicit) return;
                    if (mCapillaryJacobian.size() != mESelf.pairCount())
                        mCapillaryJacobian = core::Buffer<float>(d, mESelf.pairCount());
                    curvatureJacobian(d, mE.span<Attr::Position>(), mE.span<Attr::Normal>(), mESelf,
                                      mCapillaryJacobian.span());
                }});
        mPhases.mark("E pair table, capillary Jacobian");
    };
    // The branches' host code runs in this order, and their kernels start as it queues them:
    // the longest chain first.
    core::concurrently(d, {volumeAndMomentum, geometry, shepard});
    film_solver_kernels::finishSplat(d, mE, mEVolume.data(), mScratch.data(),
                                     mESplatThickness.data());
    lAreas(d, mL);
    mPhases.mark("L -> E finish, L areas");
}

void FilmSolver::substep(double dt) {
    runSubstep(dt);
    readBack(dt, false);
}

void FilmSolver::runSubstep(double dt, bool deferLists) {
    const core::Device d = mDevice;
    Readback* back = mReadback.data();
    const int64_t ne = mE.size();
    NormalFields nf{mE.span<Attr::Position>(),      mE.span<Attr::Normal>(),
                    mE.span<Attr::Velocity>(),      mE.span<Attr::Area>(),
                    mE.span<Attr::MeanCurvature>(), mE.span<Attr::Thickness>(),
                    mE.span<Attr::Temperature>(),   mEConcentration.span()};
    const bool implicitWaves = mP.capillaryImplicit;
    const bool pins = mEPinned.size() == ne;
    const double excess = mSetup.closed ? mGasConstant / mGasVolume - mP.ambientPressure : 0.0;
    float* vnMove = mVnSmooth.data();
    // 1. Normal dynamics on E, then 2., whose eq. (2) dilutes Gamma by the normal motion just
    // found: the Marangoni response and the stretching it resists belong to the same substep.
    auto normalDynamics = [&] {
        normalForces(d, nf, mP, excess, dt, mVn.span(), mInvMass.span(), mVnStart.span());
        mPhases.mark("normal forces");
        mLastCapillaryCorrection = KrylovResult{0, 0.0, true};
        if (implicitWaves) {
            const bool corrector = mP.capillaryCorrector;
            if (corrector) core::deviceCopy(mVnStar.data(), d, mVn.data(), d, ne * sizeof(float));
            const core::Span<const uint8_t> pinSpan =
                pins ? mEPinned.span() : core::Span<const uint8_t>{};
            mLastCapillarySolve = implicitCapillary(
                d, nf, mESelf, mCapillaryJacobian.span(), mInvMass.span(), pinSpan, mP, dt,
                mVnStart.span(), mVn.span(), std::max(0, mLastCapillarySolve.iterations),
                &back->capillarySolve);
            mPhases.mark("capillary solve");
            if (corrector) {
                mLastCapillaryCorrection = correctCapillary(
                    d, nf, mESelf, mCapillaryJacobian.span(), mInvMass.span(), pinSpan, mP, dt,
                    mVnStart.span(), mVnStar.span(), mVn.span(), mCorrectorP.span(),
                    mCorrectorN.span(), mCorrectorH.span(), mCorrectorV.span(),
                    std::max(0, mLastCapillarySolve.iterations), &back->capillaryCorrection);
                mPhases.mark("capillary corrector");
            }
        } else {
            mLastCapillarySolve = KrylovResult{0, 0.0, true};
        }
        // The surface moves with (v + v') / 2 under the implicit (trapezoidal) step, v' otherwise.
        // XSPH and the pins first, then the gas step on what will actually move (applyGasPressure):
        // its increment is added to both.
        if (implicitWaves) midpointVelocity(d, mVnStart.span(), mVn.span(), mVnMove.span());
        smoothNormalVelocity(d, nf, mESelf, static_cast<float>(mP.normalSmoothing), mVn.span(),
                             mVnSmooth.span());
        if (pins) film_solver_kernels::pinFloat(d, ne, mEPinned.data(), mVnSmooth.data());
        if (implicitWaves) {
            // XSPH is linear: smoothing the moving velocity keeps it the mean of the smoothed ends.
            smoothNormalVelocity(d, nf, mESelf, static_cast<float>(mP.normalSmoothing),
                                 mVnMove.span(), mVn.span());
            if (pins) film_solver_kernels::pinFloat(d, ne, mEPinned.data(), mVn.data());
            vnMove = mVn.data();
        }
        if (mSetup.closed)
            applyGasPressure(d, mE.span<Attr::Area>(), mInvMass.span(), mGasConstant / mGasVolume,
                             mGasVolume, dt, mVnSmooth.span(),
                             implicitWaves ? mVn.span() : core::Span<float>{},
                             pins ? mEPinned.span() : core::Span<const uint8_t>{});
        mPhases.mark("smoothing, pins, gas");
    };
    // 2. Tangential dynamics: eq. (9), then eq. (1).
    auto tangentialDynamics = [&] {
        const TangentialFields tf{
            mEConcentration.span(), mE.span<Attr::Thickness>(), mE.span<Attr::Temperature>(),
            mE.span<Attr::Velocity>(), core::Span<const float>(vnMove, ne)};
        // Eq. (9) sees the divergence that eq. (3) then applies (images across an open film's
        // wire), so the Marangoni response resists the compression the film actually gets.
        const WireImages images = wireImages();
        mLastSolve =
            tangentialStep(d, selfContext(mE, mESelf), tf, mP, dt, mGammaSolved, mUt.span(),
                           std::max(0, mLastSolve.iterations), &back->surfactantSolve, &mEPairs,
                           images.edge.kind != OpenEdge::Kind::None ? &images : nullptr);
        if (mP.tangentialSmoothing > 0) {
            // mScratch is free until the redistribution below overwrites it.
            smoothTangentialVelocity(d, nf, mESelf, static_cast<float>(mP.tangentialSmoothing),
                                     mUt.span(), mScratch.span());
            std::swap(mUt, mScratch);
        }
        if (pins) film_solver_kernels::pinVec(d, ne, mEPinned.data(), mUt.data());
        mPhases.mark("tangential (eq. 9, eq. 1)");
    };
    normalDynamics();
    tangentialDynamics();
    film_solver_kernels::composeVelocity(d, mE, mVnSmooth.data(), mUt.data());
    // 3. E -> L, and L's thickness and temperature.
    // With an open film's wire, images of E across it enter the fit (surface/open_edge.h): L's
    // velocity vanishes at the wire, so L does not drain across it.
    const bool wire = mEdge.kind != OpenEdge::Kind::None;
    gatherApic(d, mE, mL, mLToE, wire ? &mEdge : nullptr);
    if (pins) {
        const int64_t nl = mL.size();
        const uint8_t* pin = mLPinned.data();
        film_solver_kernels::pinVec(d, nl, pin, mL.data<Attr::Velocity>());
        film_solver_kernels::pinVec(d, nl, pin, mL.data<Attr::AffineX>());
        film_solver_kernels::pinVec(d, nl, pin, mL.data<Attr::AffineY>());
        film_solver_kernels::pinVec(d, nl, pin, mL.data<Attr::AffineZ>());
    }
    const float* divE = nullptr;
    if (mP.thicknessDivergence == ThicknessDivergence::SurfaceOperator) {
        // The divergence of the motion the surface takes: the moving normal velocity (the
        // trapezoidal step's (v + v') / 2) and the new tangential velocity. mScratch is free
        // until the redistribution below.
        film_solver_kernels::composeVelocityInto(d, mE, vnMove, mUt.data(), mScratch.data());
        const core::Span<const Vec3f> vE = mScratch.span();
        // At an open film's wire eq. (12)'s difference form keeps -v_A . sum_B a_B gradW(A,B),
        // which integrates to a spurious compression of the film wherever it flows along the
        // wire's normal; the images across the wire remove it (surface/open_edge.h).
        if (wire)
            surface::mirroredDivergence(d, selfContext(mE, mESelf), wireImages(), vE,
                                        mEDivergence.span());
        else
            surfaceDivergence(d, selfContext(mE, mESelf), vE, vE, mEDivergence.span());
        divE = mEDivergence.data();
    }
    // A free bubble carries its ambient field (the warm base a scene sets under it): it sinks
    // under its film's weight at up to c_d's terminal speed, 0.15 m/s, and a field fixed in
    // space would heat it without bound (300 K/m is 300 K a metre below).
    const bool carried = mSetup.closed && !pins && mP.temperatureFollowsFilm;
    if (carried) film_solver_kernels::centroidShiftInto(d, mE, mCenter, &back->ambientShift);
    updateThicknessAndTemperature(d, mL, mE, mESplatThickness.data(), divE, mLToE, mP, dt,
                                  &back->maxDilation, carried ? &back->ambientShift : nullptr);
    mPhases.mark("E -> L gather, L scalars");
    // 4. Advect, project L onto E's surface, redistribute E.
    if (mSetup.closed)
        volumeFluxInto(d, mE.span<Attr::Area>(), core::Span<const float>(vnMove, ne),
                       &back->volumeFlux);
    // A free bubble's E also follow its mean (drift) velocity tangentially: with the normal
    // motion alone they slide to the lee side of a drifting bubble (docs/design/film.md).
    if (!pins) film_solver_kernels::meanVelocityInto(d, mE, &back->drift);
    // L spreads toward uniform coverage before it moves, on the lists of its current positions.
    if (mP.lagrangianSpreading > 0)
        spreadLagrangian(d, mE, mESelf, mEToL, mLToE, mL, mLPinned.span(), mEdge,
                         mP.lagrangianSpreading, dt, mP.lagrangianSpreadingCap, mSpacing,
                         mECoverage.span());
    film_solver_kernels::advectE(d, mE, vnMove, pins ? nullptr : &back->drift, dt);
    film_solver_kernels::advectL(d, mL, dt);
    // L's projection onto the advected E beside E's redistribution, which reads those positions
    // too but writes its new ones to mScratch.
    core::concurrently(
        d, {[&] {
                projectOntoSurface(d, mL.span<Attr::Position>(), mL.span<Attr::Normal>(),
                                   mE.span<Attr::Position>(), mLToE, mLPinned.span());
                if (mEdge.kind == OpenEdge::Kind::Frame)
                    film_solver_kernels::keepInsideFrame(d, mL, mLPinned.data(), mEdge);
                mPhases.mark("advect, project L");
            },
            [&] {
                redistributeSurfacePoints(d, mE.span<Attr::Position>(), mE.span<Attr::Normal>(),
                                          mESelf, static_cast<float>(mSpacing),
                                          static_cast<float>(mP.redistributionStrength),
                                          static_cast<float>(mP.redistributionCap), mEFrozen.span(),
                                          mEdge, mScratch.span());
                mPhases.mark("redistribute E");
            }});
    std::swap(mE.buffer<Attr::Position>(), mScratch);
    // 5. Geometry and L -> E of the new state.
    updateSurface(deferLists);
    mLastDt = dt;
}

void FilmSolver::queueLimitInputs(Readback* r, bool guardScans) const {
    // Independent reductions into distinct fields of *r, in three branches.
    auto speeds = [&] {
        film_solver_kernels::limitSpeedsInto(mDevice, mE, mL, mEConcentration.data(), mP,
                                             &r->speedE, &r->speedL, &r->capillarySpeed);
    };
    auto definiteness = [&] {
        const TangentialFields tf{mEConcentration.span(), mE.span<Attr::Thickness>(),
                                  mE.span<Attr::Temperature>(), mE.span<Attr::Velocity>()};
        definitenessRateInto(mDevice, selfContext(mE, mESelf), tf, mP, &r->definitenessRate);
    };
    auto scans = [&] {
        if (!guardScans) return;
        // L's check is reported first: it is the material set, where a bad value starts (E's
        // fields are averages of L's and would name a neighbour of the culprit).
        guardScansInto(mDevice,
                       ParticleCheck::of(mL.span<Attr::Position>(), mL.span<Attr::Velocity>(),
                                         mL.span<Attr::Thickness>(), mWeightSums.span(), mP),
                       mL.size(),
                       ParticleCheck::of(mE.span<Attr::Position>(), mE.span<Attr::Velocity>(),
                                         mE.span<Attr::Thickness>(), {}, mP),
                       mE, mEConcentration.data(), mP, &r->lFault, &r->eFault, &r->tension);
    };
    core::concurrently(mDevice, {speeds, definiteness, scans});
}

StepLimits FilmSolver::limitsFrom(const Readback& r) const {
    StepInputs in;
    in.spacing = mSpacing;
    in.peakSpeed = std::max(r.speedE, r.speedL);
    in.capillarySpeed = r.capillarySpeed;
    in.definitenessRate = r.definitenessRate;
    in.maxDilation = mMaxDilation;
    return stepLimits(mP, in);
}

StepLimits FilmSolver::limits() const {
    // The four maxima stay on the device until one copy brings them all: one wait, not four.
    core::Buffer<Readback> back(mDevice, 1);
    queueLimitInputs(back.data(), false);
    Readback host;
    core::deviceCopy(&host, core::Device::Cpu, back.data(), mDevice,
                     offsetof(Readback, maxDilation));  // the one wait
    return limitsFrom(host);
}

FilmSolver::Readback FilmSolver::readBack(double dt, bool guardScans, int saveSlot) {
    Readback* r = mReadback.data();
    if (saveSlot >= 0)
        core::concurrently(
            mDevice, {[&] { queueLimitInputs(r, guardScans); }, [&] { queueSave(saveSlot); }});
    else
        queueLimitInputs(r, guardScans);
    Readback host;
    core::deviceCopy(&host, core::Device::Cpu, r, mDevice, sizeof(host));  // the substep's one wait
    mMaxDilation = host.maxDilation;
    if (mSetup.closed) mGasVolume += dt * host.volumeFlux;
    if (mLastSolve.pending()) mLastSolve = host.surfactantSolve.result();
    if (mLastCapillarySolve.pending()) mLastCapillarySolve = host.capillarySolve.result();
    if (mLastCapillaryCorrection.pending())
        mLastCapillaryCorrection = host.capillaryCorrection.result();
    return host;
}

FilmDiagnostics FilmSolver::diagnostics() const {
    using namespace film_solver_kernels;
    FilmDiagnostics r;
    r.liquidVolume = sumFloat(mDevice, mL.data<Attr::Volume>(), mL.size());
    r.surfactantAmount = sumFloat(mDevice, mL.data<Attr::Surfactant>(), mL.size());
    r.splattedVolume = sumFloat(mDevice, mEVolume.data(), mE.size());
    r.area = sumFloat(mDevice, mE.data<Attr::Area>(), mE.size());
    double g = 0, h = 0;
    surfaceMeans(mDevice, mE, mEConcentration.data(), mP, &g, &h);
    r.meanSurfaceTension = g / r.area;
    r.meanCurvature = h / r.area;
    r.enclosedVolume =
        enclosedVolume(mDevice, mE.span<Attr::Position>(), mE.span<Attr::Normal>(),
                       mE.span<Attr::Area>(), mVolumeAboutCenter ? &mCenter : nullptr);
    if (mSetup.closed) {
        r.gasVolume = mGasVolume;
        r.gasExcessPressure = mGasConstant / mGasVolume - mP.ambientPressure;
    }
    r.peakSpeed = peakParticleSpeed();
    r.minThickness = -maxFloat(mDevice, mL.data<Attr::Thickness>(), mL.size(), -1.0);
    r.maxThickness = maxFloat(mDevice, mL.data<Attr::Thickness>(), mL.size(), 1.0);
    return r;
}

double FilmSolver::peakParticleSpeed() const {
    return std::max(film_solver_kernels::peakSpeed(mDevice, mE.data<Attr::Velocity>(), mE.size()),
                    film_solver_kernels::peakSpeed(mDevice, mL.data<Attr::Velocity>(), mL.size()));
}

}  // namespace rime::film
