// Compiled by nvcc in CUDA builds (every film/*.cpp is an XPU source).
#include "film/tangential.h"

#include "core/error.h"
#include "core/parallel.h"
#include "film/surfactant_solve.h"

namespace rime::film {

using linalg::AggregationMultigrid;
using linalg::bicgstab;
using linalg::KrylovOptions;
using linalg::KrylovOutcome;
using linalg::KrylovResult;
using linalg::MultigridOptions;
using linalg::solveLinear;
using linalg::SparseOperator;
using surface::gradientAt;
using surface::laplacianAt;
using surface::OperatorContext;
using surface::PairTable;

using core::Vec3d;
using core::Vec3f;

namespace tangential_kernels {

// u*: the tangential part of v*, with the air drag toward the wind integrated implicitly,
// and the tangential force density f = rho g_t (N/m^3).
void dragAndForce(core::Device d, const OperatorContext c, const Vec3f* v, const float* eta,
                  FilmParams p, double dt, Vec3f* uStar, Vec3f* force) {
    const Vec3f g = p.gravity, w = p.wind;
    const double rho = p.density, cd = p.airDrag;
    core::ParallelFor(
        d, c.targetCount, RIME_XPU_LAMBDA(int64_t i) {
            const Vec3f n = c.targetN[i];
            const Vec3f u = v[i] - n * dot(v[i], n);
            const Vec3f wt = w - n * dot(w, n);
            const double rate = dt * cd / (rho * eta[i]);
            uStar[i] = (u + wt * static_cast<float>(rate)) * static_cast<float>(1.0 / (1.0 + rate));
            force[i] = (g - n * dot(g, n)) * static_cast<float>(rho);
        });
}

void marangoniUpdate(core::Device d, const OperatorContext c, const double* gamma, const double* T,
                     const float* gammaStar, const float* eta, const Vec3f* uStar,
                     const Vec3f* force, FilmParams p, double dt, Vec3f* out) {
    const double k1 = p.marangoniStiffness(), rho = p.density;
    core::WarpRows(
        d, c.targetCount, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const Vec3d gG = gradientAt<double>(c, i, gamma[i], gamma, lane, lanes);
            const Vec3d gT = gradientAt<double>(c, i, T[i], T, lane, lanes);
            if (lane != 0) return;
            const Vec3d m =
                (gG * T[i] + gT * static_cast<double>(gammaStar[i])) * (dt * k1 / eta[i]);
            const Vec3f fi = force[i];
            Vec3d u{uStar[i].x - m.x + dt * fi.x / rho, uStar[i].y - m.y + dt * fi.y / rho,
                    uStar[i].z - m.z + dt * fi.z / rho};
            const Vec3f nf = c.targetN[i];
            const Vec3d n{nf.x, nf.y, nf.z};
            u -= n * dot(u, n);
            out[i] = {static_cast<float>(u.x), static_cast<float>(u.y), static_cast<float>(u.z)};
        });
}

// u* + v_n n, v_n from normalMotion (the substep's normal motion) or, when null, from v.
void dilatingVelocity(core::Device d, const OperatorContext c, const Vec3f* v, const Vec3f* uStar,
                      const float* normalMotion, Vec3f* out) {
    core::ParallelFor(
        d, c.targetCount, RIME_XPU_LAMBDA(int64_t i) {
            const Vec3f n = c.targetN[i];
            out[i] = uStar[i] + n * (normalMotion ? normalMotion[i] : dot(v[i], n));
        });
}

void toDouble(core::Device d, int64_t n, const float* in, double* out) {
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) { out[i] = in[i]; });
}

void maxDefiniteness(core::Device d, const OperatorContext c, const double* invEta, const double* T,
                     const float* gammaStar, double k1, double* out) {
    // The rows' rates a warp each (core::WarpRows), then their maximum.
    core::Buffer<double> rateBuf(d, c.targetCount);
    double* rate = rateBuf.data();
    core::WarpRows(
        d, c.targetCount, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const Vec3d gi = gradientAt<double>(c, i, invEta[i], invEta, lane, lanes);
            const Vec3d gt = gradientAt<double>(c, i, T[i], T, lane, lanes);
            const double lapT = laplacianAt<double>(c, i, T[i], T, lane, lanes);
            if (lane != 0) return;
            const double x = (dot(gi, gt) + invEta[i] * lapT) * k1 * gammaStar[i];
            rate[i] = x > 0.0 ? x : 0.0;
        });
    core::ReduceInto(
        d, c.targetCount, 0.0, RIME_XPU_LAMBDA(int64_t i)->double { return rate[i]; },
        RIME_XPU_LAMBDA(double a, double b)->double { return a > b ? a : b; }, out);
}

void invert(core::Device d, int64_t n, const float* in, double* out) {
    core::ParallelFor(
        d, n, RIME_XPU_LAMBDA(int64_t i) { out[i] = 1.0 / in[i]; });
}

}  // namespace tangential_kernels

KrylovResult tangentialStep(core::Device d, const OperatorContext& c, const TangentialFields& f,
                            const FilmParams& p, double dt, core::Buffer<double>& gamma,
                            core::Span<Vec3f> uOut, int expectedIterations, KrylovOutcome* outcome,
                            const PairTable* pairs, const surface::WireImages* images) {
    const int64_t n = c.targetCount;
    if (f.gammaStar.size() != n || f.thickness.size() != n || f.temperature.size() != n ||
        f.velocity.size() != n || uOut.size() != n)
        throw Error("tangentialStep: field sizes do not match the surface set");
    core::Buffer<Vec3f> uStar(d, n), force(d, n);
    tangential_kernels::dragAndForce(d, c, f.velocity.data(), f.thickness.data(), p, dt,
                                     uStar.data(), force.data());
    const SurfactantParams sp = SurfactantParams::of(p, dt);
    const SurfactantSystem system(d, c, f.gammaStar, f.thickness, f.temperature, sp, pairs);
    // Eq. (2) dilutes Gamma by the divergence of the whole motion, u + v_n n: the normal part
    // 2 H v_n is the stretching of a curved film that moves normally (the normal motion of this
    // substep, f.normalMotion). Without it the Marangoni response to a wobble lags a substep
    // behind the stretching, and the backward-Euler solve dissipates the elastic energy the lag
    // stores: a damping of the shape modes first order in dt (docs/design/film.md).
    core::Buffer<Vec3f> motion(d, n);
    tangential_kernels::dilatingVelocity(d, c, f.velocity.data(), uStar.data(),
                                         f.normalMotion.size() == n ? f.normalMotion.data()
                                                                    : nullptr,
                                         motion.data());
    const core::Buffer<double> rhs = system.rhs(motion.span(), force.span(), images);
    gamma.resize(n);
    tangential_kernels::toDouble(d, n, f.gammaStar.data(), gamma.data());
    KrylovOptions opt;
    opt.tolerance = p.solverTolerance;
    opt.maxIterations = p.solverMaxIterations;
    opt.expectedIterations = expectedIterations;
    opt.persistentKernel = p.persistentSolves;
    opt.outcomeOnDevice = outcome;
    KrylovResult r;
    const bool pair = p.surfactantLaplacian == SurfactantLaplacian::Pair;
    const bool fused = pair && p.assembledSolves;
    if (p.surfactantPreconditioner == SurfactantPreconditioner::Multigrid && pair &&
        n >= p.multigridMinRows) {
        // The assembled matrix serves the products too: 12 bytes a pair against the
        // matrix-free product's 24 and its two sums.
        const AggregationMultigrid multigrid(d, system.matrix(), MultigridOptions{});
        opt.preconditioner = &multigrid;
        if (fused) {
            r = bicgstab(d, multigrid.fineMatrix().view(), rhs, gamma, opt);
        } else {
            const SparseOperator a(d, multigrid.fineMatrix());
            r = solveLinear(d, a, rhs, gamma, opt);
        }
    } else if (fused) {
        core::Buffer<double> values, diagonal;
        r = bicgstab(d, system.assemble(values, diagonal), rhs, gamma, opt);
    } else {
        r = system.solve(rhs, gamma, opt);
    }
    core::Buffer<double> T(d, n);
    tangential_kernels::toDouble(d, n, f.temperature.data(), T.data());
    tangential_kernels::marangoniUpdate(d, c, gamma.data(), T.data(), f.gammaStar.data(),
                                        f.thickness.data(), uStar.data(), force.data(), p, dt,
                                        uOut.data());
    return r;
}

void definitenessRateInto(core::Device d, const OperatorContext& c, const TangentialFields& f,
                          const FilmParams& p, double* out) {
    const int64_t n = c.targetCount;
    core::Buffer<double> invEta(d, n), T(d, n);
    tangential_kernels::invert(d, n, f.thickness.data(), invEta.data());
    tangential_kernels::toDouble(d, n, f.temperature.data(), T.data());
    tangential_kernels::maxDefiniteness(d, c, invEta.data(), T.data(), f.gammaStar.data(),
                                        p.marangoniStiffness(), out);
}

}  // namespace rime::film
