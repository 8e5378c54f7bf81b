// Compiled by nvcc in CUDA builds (every film/*.cpp is an XPU source).
#include "film/capillary_implicit.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/warp.h"
#include "linalg/sparse_matrix.h"
#include "surface/geometry.h"
#include "film/tangential.h"

namespace rime::film {

using linalg::bicgstab;
using linalg::KrylovOptions;
using linalg::KrylovOutcome;
using linalg::KrylovResult;
using linalg::LinearOperator;
using linalg::SparseMatrixView;
using surface::Neighborhood;
using surface::NeighborView;

namespace {

// y = x + c (J x) on free rows, y = x on pinned ones.
class CapillarySystem : public LinearOperator {
public:
    CapillarySystem(core::Device d, NeighborView nb, const float* jacobian, const double* c,
                    const uint8_t* pinned)
        : mDevice(d), mNb(nb), mJ(jacobian), mC(c), mPinned(pinned) {}
    void apply(const core::Buffer<double>& xBuf, core::Buffer<double>& yBuf) const override {
        const NeighborView nb = mNb;
        const float* J = mJ;
        const double* c = mC;
        const uint8_t* pin = mPinned;
        const double* x = xBuf.data();
        double* y = yBuf.data();
        core::ParallelFor(
            mDevice, nb.targetCount, RIME_XPU_LAMBDA(int64_t i) {
                if (pin && pin[i]) {
                    y[i] = x[i];
                    return;
                }
                double s = 0.0;
                for (uint64_t k = nb.begin(i); k < nb.end(i); ++k)
                    s += static_cast<double>(J[k]) * x[nb.indices[k]];
                y[i] = x[i] + c[i] * s;
            });
    }

private:
    core::Device mDevice;
    NeighborView mNb;
    const float* mJ;
    const double* mC;
    const uint8_t* mPinned;
};

}  // namespace

KrylovResult implicitCapillary(core::Device d, const NormalFields& f, const Neighborhood& self,
                               core::Span<const float> jacobian, core::Span<const float> invMass,
                               core::Span<const uint8_t> pinned, const FilmParams& p, double dt,
                               core::Span<const float> vStart, core::Span<float> vn,
                               int expectedIterations, KrylovOutcome* outcome) {
    const int64_t n = vn.size();
    if (self.targetCount() != n || jacobian.size() != self.pairCount() || invMass.size() != n ||
        vStart.size() != n || f.temperature.size() != n || f.concentration.size() != n)
        throw Error("implicitCapillary: sizes do not match");
    const NeighborView nb = self.view();
    const float* J = jacobian.data();
    const float* im = invMass.data();
    const float* T = f.temperature.data();
    const float* G = f.concentration.data();
    const float* v0 = vStart.data();
    const uint8_t* pin = pinned.size() == n ? pinned.data() : nullptr;
    float* v = vn.data();
    core::Buffer<double> c(d, n), rhs(d, n), x(d, n);
    double* cd = c.data();
    double* b = rhs.data();
    double* xd = x.data();
    // I + cJ assembled on the neighbourhood's own rows (values c_i J_k, unit diagonal; pinned
    // rows the identity) for the fused BiCGSTAB.
    const bool assembled = p.assembledSolves;
    core::Buffer<double> values(d, assembled ? self.pairCount() : 0), unit(d, assembled ? n : 0);
    double* val = values.data();
    double* diag = unit.data();
    const double gamma0 = p.surfaceTension0, sR = p.marangoniScale * p.gasConstant;
    const double scale = 4.0 * p.capillaryImplicitWeight * dt * dt;
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) {
            cd[i] = scale * surfaceTension(gamma0, sR, T[i], G[i]) * im[i];
        });
    // A warp per row on CUDA (core::WarpRows: a thread walking its row alone is latency-bound at
    // 1 200 rows); the CPU's plain row loop.
    core::WarpRows(
        d, n, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const bool pinnedRow = pin && pin[i];
            const uint64_t first = nb.begin(i) + static_cast<uint64_t>(lane),
                           step = static_cast<uint64_t>(lanes);
            if (assembled) {
                const double ci = pinnedRow ? 0.0 : cd[i];
                for (uint64_t k = first; k < nb.end(i); k += step)
                    val[k] = ci * static_cast<double>(J[k]);
                if (lane == 0) diag[i] = 1.0;
            }
            if (pinnedRow) {
                if (lane == 0) {
                    b[i] = 0.0;
                    xd[i] = 0.0;
                }
                return;
            }
            double s = 0.0;
            for (uint64_t k = first; k < nb.end(i); k += step)
                s += static_cast<double>(J[k]) * v0[nb.indices[k]];
            s = core::WarpSum(s, lanes);
            if (lane == 0) {
                b[i] = static_cast<double>(v[i]) - cd[i] * s;
                xd[i] = v[i];  // v* is a good first guess: the implicit part is a correction
            }
        });
    KrylovOptions options;
    options.tolerance = p.capillaryTolerance;
    options.maxIterations = p.solverMaxIterations;
    options.expectedIterations = expectedIterations;
    options.persistentKernel = p.persistentSolves;
    options.outcomeOnDevice = outcome;
    KrylovResult result;
    if (assembled) {
        result =
            bicgstab(d, SparseMatrixView{n, nb.offsets, nb.indices, val, diag}, rhs, x, options);
    } else {
        result = bicgstab(d, CapillarySystem(d, nb, J, cd, pin), rhs, x, options);
    }
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) { v[i] = static_cast<float>(xd[i]); });
    return result;
}

KrylovResult correctCapillary(core::Device d, const NormalFields& f, const Neighborhood& self,
                              core::Span<const float> jacobian, core::Span<const float> invMass,
                              core::Span<const uint8_t> pinned, const FilmParams& p, double dt,
                              core::Span<const float> vStart, core::Span<const float> vStar,
                              core::Span<float> vn, core::Span<core::Vec3f> scratchP,
                              core::Span<core::Vec3f> scratchN, core::Span<float> scratchH,
                              core::Span<float> scratchV, int expectedIterations,
                              KrylovOutcome* outcome) {
    const int64_t n = vn.size();
    if (vStar.size() != n || scratchP.size() != n || scratchN.size() != n ||
        scratchH.size() != n || scratchV.size() != n || f.position.size() != n)
        throw Error("correctCapillary: sizes do not match");
    const core::Vec3f* X = f.position.data();
    const core::Vec3f* N = f.normal.data();
    const float* v0 = vStart.data();
    const float* v1 = vn.data();
    const uint8_t* pin = pinned.size() == n ? pinned.data() : nullptr;
    core::Vec3f* xp = scratchP.data();
    core::Vec3f* np = scratchN.data();
    const float fdt = static_cast<float>(dt);
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) {
            const float move = pin && pin[i] ? 0.0f : 0.5f * fdt * (v0[i] + v1[i]);
            xp[i] = X[i] + N[i] * move;
            np[i] = N[i];
        });
    surface::fitSurfaceFrames(d, scratchP, self, scratchN, {}, scratchH);
    // vn <- v* - (2 gamma dt / m)(H(x'_0) - H(x)); scratchV <- -v'_0, the "start" velocity whose
    // -cJ term implicitCapillary adds to its right-hand side.
    const float* vs = vStar.data();
    const float* H = f.curvature.data();
    const float* Hp = scratchH.data();
    const float* im = invMass.data();
    const float* T = f.temperature.data();
    const float* G = f.concentration.data();
    float* v = vn.data();
    float* neg = scratchV.data();
    const double gamma0 = p.surfaceTension0, sR = p.marangoniScale * p.gasConstant;
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) {
            neg[i] = -v[i];
            const double gamma = surfaceTension(gamma0, sR, T[i], G[i]);
            v[i] = static_cast<float>(static_cast<double>(vs[i]) -
                                      2.0 * gamma * dt * im[i] *
                                          (static_cast<double>(Hp[i]) - static_cast<double>(H[i])));
        });
    return implicitCapillary(d, f, self, jacobian, invMass, pinned, p, dt, scratchV, vn,
                             expectedIterations, outcome);
}

void midpointVelocity(core::Device d, core::Span<const float> vStart, core::Span<const float> vn,
                      core::Span<float> out) {
    const float* a = vStart.data();
    const float* b = vn.data();
    float* o = out.data();
    core::ParallelFor(
        d, out.size(), RIME_XPU_LAMBDA(int64_t i) { o[i] = 0.5f * (a[i] + b[i]); });
}

}  // namespace rime::film
