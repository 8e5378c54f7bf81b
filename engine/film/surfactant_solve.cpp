#include "film/surfactant_solve.h"

#include "core/error.h"
#include "core/parallel.h"

namespace rime::film {

using linalg::KrylovOptions;
using linalg::KrylovResult;
using linalg::solveLinear;
using linalg::SparseMatrix;
using linalg::SparseMatrixView;
using surface::adjointDivergenceTerm;
using surface::divergenceAt;
using surface::gradientAt;
using surface::gradientTerm;
using surface::laplacianAt;
using surface::OperatorContext;
using surface::PairTable;
using surface::PairView;

using core::Vec3d;
using core::Vec3f;

namespace detail {

// The lagged coefficient fields of eq. (9). A free function: nvcc allows no
// extended lambda inside a constructor.
void surfactantCoefficients(core::Device d, const OperatorContext& c,
                            core::Span<const float> gammaStar, core::Span<const float> thickness,
                            core::Span<const float> temperature, const SurfactantParams& params,
                            double* c0, double* k, Vec3d* b) {
    const int64_t n = c.targetCount;
    core::Buffer<double> invEta(d, n), temp(d, n);
    core::Buffer<Vec3d> gInvEta(d, n), gT(d, n);
    double* ie = invEta.data();
    double* tt = temp.data();
    const float* eta = thickness.data();
    const float* T = temperature.data();
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) {
            ie[i] = 1.0 / eta[i];
            tt[i] = T[i];
        });
    Vec3d* gie = gInvEta.data();
    Vec3d* gt = gT.data();
    const float* gs = gammaStar.data();
    const double kappa = params.kappa(), dt = params.dt;
    // One warp per row on CUDA (core::WarpRows): the gradients, then T's Laplacian, and the
    // coefficients from them (the serial row sums on the CPU).
    core::WarpRows(
        d, n, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const Vec3d gi = gradientAt<double>(c, i, ie[i], ie, lane, lanes);
            const Vec3d g = gradientAt<double>(c, i, tt[i], tt, lane, lanes);
            const double lapT = laplacianAt<double>(c, i, tt[i], tt, lane, lanes);
            if (lane != 0) return;
            gie[i] = gi;
            gt[i] = g;
            c0[i] = kappa * (dot(gi, g) + ie[i] * lapT) - 1.0 / (dt * gs[i]);
            b[i] = (gi * tt[i] + g * (2.0 * ie[i])) * kappa;
            k[i] = kappa * tt[i] * ie[i];
        });
}

// The entries of matrix(); a free function for nvcc's lambdas. A warp per row on CUDA
// (core::WarpRows: a thread walking its row alone is latency-bound at 1 200 rows).
void surfactantEntries(core::Device d, int64_t n, const PairView pv, const float* area,
                       const double* c0, const double* k, const Vec3d* b, double* values,
                       double* diagonal) {
    core::WarpRows(
        d, n, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            double offSum = 0.0;
            for (uint64_t kk = pv.offsets[i] + static_cast<uint64_t>(lane); kk < pv.offsets[i + 1];
                 kk += static_cast<uint64_t>(lanes)) {
                const Vec3f gw = pv.gradW[kk];
                const double a = (b[i].x * gw.x + b[i].y * gw.y + b[i].z * gw.z) *
                                     static_cast<double>(area[pv.source[kk]]) +
                                 k[i] * static_cast<double>(pv.lapWeight[kk]);
                values[kk] = a;
                offSum += a;
            }
            offSum = core::WarpSum(offSum, lanes);
            if (lane == 0) diagonal[i] = c0[i] - offSum;
        });
}

}  // namespace detail

SurfactantSystem::SurfactantSystem(core::Device d, const OperatorContext& c,
                                   core::Span<const float> gammaStar,
                                   core::Span<const float> thickness,
                                   core::Span<const float> temperature,
                                   const SurfactantParams& params, const PairTable* pairs)
    : mDevice(d),
      mC(c),
      mParams(params),
      mC0(d, c.targetCount),
      mK(d, c.targetCount),
      mB(d, c.targetCount),
      mOwnPairs(pairs ? PairTable() : PairTable(d, c)),
      mCallerPairs(pairs),
      mGrad(d, params.laplacian == SurfactantLaplacian::Pair ? 0 : c.targetCount) {
    const int64_t n = c.targetCount;
    if (gammaStar.size() != n || thickness.size() != n || temperature.size() != n)
        throw Error("surfactant system: field sizes do not match the surface set");
    detail::surfactantCoefficients(d, c, gammaStar, thickness, temperature, params, mC0.data(),
                                   mK.data(), mB.data());
}

namespace {

// One row's sums of the compact product: grad_s G and the pair Laplacian, folded together.
struct GradientAndLaplacian {
    Vec3d gradient;
    double laplacian;
};

}  // namespace

void SurfactantSystem::apply(const core::Buffer<double>& xBuf, core::Buffer<double>& yBuf) const {
    const PairView pv = pairs().view();
    const float* area = mC.source.area;
    const double* x = xBuf.data();
    double* y = yBuf.data();
    const double* c0 = mC0.data();
    const double* k = mK.data();
    const Vec3d* b = mB.data();
    if (mParams.laplacian == SurfactantLaplacian::Pair) {
        core::RowFold(
            mDevice, mC.targetCount, pv.offsets, GradientAndLaplacian{},
            RIME_XPU_LAMBDA(int64_t i, uint64_t kk) {
                return GradientAndLaplacian{
                    gradientTerm<double>(pv, area, kk, x[i], x),
                    static_cast<double>(pv.lapWeight[kk]) * (x[pv.source[kk]] - x[i])};
            },
            RIME_XPU_LAMBDA(const GradientAndLaplacian& u, const GradientAndLaplacian& w) {
                return GradientAndLaplacian{u.gradient + w.gradient, u.laplacian + w.laplacian};
            },
            RIME_XPU_LAMBDA(int64_t i, const GradientAndLaplacian& t) {
                y[i] = c0[i] * x[i] + dot(b[i], t.gradient) + k[i] * t.laplacian;
            });
        return;
    }
    Vec3d* g = mGrad.data();
    core::RowFold(
        mDevice, mC.targetCount, pv.offsets, Vec3d{},
        RIME_XPU_LAMBDA(int64_t i, uint64_t kk) {
            return gradientTerm<double>(pv, area, kk, x[i], x);
        },
        RIME_XPU_LAMBDA(const Vec3d& u, const Vec3d& w) { return u + w; },
        RIME_XPU_LAMBDA(int64_t i, const Vec3d& total) { g[i] = total; });
    core::RowFold(
        mDevice, mC.targetCount, pv.offsets, 0.0,
        RIME_XPU_LAMBDA(int64_t i, uint64_t kk) {
            return adjointDivergenceTerm<double>(pv, area, kk, g[i], g);
        },
        RIME_XPU_LAMBDA(double u, double w) { return u + w; },
        RIME_XPU_LAMBDA(int64_t i, double div) {
            y[i] = c0[i] * x[i] + dot(b[i], g[i]) + k[i] * div;
        });
}

core::Buffer<double> SurfactantSystem::rhs(core::Span<const Vec3f> velocity,
                                           core::Span<const Vec3f> force,
                                           const surface::WireImages* images) const {
    const int64_t n = mC.targetCount;
    if (velocity.size() != n || force.size() != n)
        throw Error("surfactant system: velocity or force has the wrong size");
    core::Buffer<Vec3d> u(mDevice, n), f(mDevice, n);
    core::Buffer<double> out(mDevice, n);
    Vec3d* ud = u.data();
    Vec3d* fd = f.data();
    const Vec3f* us = velocity.data();
    const Vec3f* fs = force.data();
    core::ParallelFor(
        mDevice, n, RIME_XPU_LAMBDA(int64_t i) {
            ud[i] = {us[i].x, us[i].y, us[i].z};
            fd[i] = {fs[i].x, fs[i].y, fs[i].z};
        });
    const OperatorContext c = mC;
    const double dt = mParams.dt, rho = mParams.density;
    double* o = out.data();
    if (images) {
        const surface::OpenEdge e = images->edge;
        const float* area = images->area.data();
        core::WarpRows(
            mDevice, n, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
                const double du =
                    surface::mirroredDivergenceAt<double>(c, e, area, i, ud[i], ud, lane, lanes);
                const double df =
                    surface::mirroredDivergenceAt<double>(c, e, area, i, fd[i], fd, lane, lanes);
                if (lane == 0) o[i] = du - 1.0 / dt + dt / rho * df;
            });
        return out;
    }
    core::WarpRows(
        mDevice, n, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const double du = divergenceAt<double>(c, i, ud[i], ud, lane, lanes);
            const double df = divergenceAt<double>(c, i, fd[i], fd, lane, lanes);
            if (lane == 0) o[i] = du - 1.0 / dt + dt / rho * df;
        });
    return out;
}

SparseMatrixView SurfactantSystem::assemble(core::Buffer<double>& values,
                                            core::Buffer<double>& diagonal) const {
    if (mParams.laplacian != SurfactantLaplacian::Pair)
        throw Error("surfactant system: an explicit matrix needs the pair Laplacian");
    const int64_t n = mC.targetCount;
    const PairView pv = pairs().view();
    values = core::Buffer<double>(mDevice, pairs().pairCapacity());
    diagonal = core::Buffer<double>(mDevice, n);
    detail::surfactantEntries(mDevice, n, pv, mC.source.area, mC0.data(), mK.data(), mB.data(),
                              values.data(), diagonal.data());
    return SparseMatrixView{n, pv.offsets, pv.source, values.data(), diagonal.data()};
}

SparseMatrix SurfactantSystem::matrix() const {
    const int64_t n = mC.targetCount, nnz = pairs().pairCount();
    SparseMatrix a;
    const SparseMatrixView entries = assemble(a.values, a.diagonal);
    a.rows = n;
    a.offsets = core::Buffer<uint64_t>(mDevice, n + 1);
    a.columns = core::Buffer<uint32_t>(mDevice, nnz);
    core::deviceCopy(a.offsets.data(), mDevice, entries.offsets, mDevice,
                     sizeof(uint64_t) * static_cast<size_t>(n + 1));
    if (nnz)
        core::deviceCopy(a.columns.data(), mDevice, entries.columns, mDevice,
                         sizeof(uint32_t) * static_cast<size_t>(nnz));
    return a;
}

KrylovResult SurfactantSystem::solve(const core::Buffer<double>& rhs, core::Buffer<double>& gamma,
                                     const KrylovOptions& options) const {
    if (rhs.size() != size() || gamma.size() != size())
        throw Error("surfactant system: rhs or solution has the wrong size");
    return solveLinear(mDevice, *this, rhs, gamma, options);
}

}  // namespace rime::film
