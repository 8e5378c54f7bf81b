// The implicit surfactant equation [Liu2025Supp, eq. 9] as a real linear system on a surface
// set (E), solved by BiCGSTAB on its assembled matrix or matrix-free:
//
//   c0 G + b . grad_s G + k div_s(grad_s G) = rhs,
//   c0  = kappa (grad_s(1/eta) . grad_s T + (1/eta) lap_s T) - 1/(dt G*)
//   b   = kappa (T grad_s(1/eta) + (2/eta) grad_s T)
//   k   = kappa T / eta,           kappa = dt 2 Rbar s / rho
//   rhs = div_s u* - 1/dt + dt (grad_s(1/rho) . f + (1/rho) div_s f)
//
// G is the surfactant concentration (mol/m^2), T, eta and G* are lagged (starred) values. It is
// eq. (9) with the supplement's typos read as in docs/design/film.md: eq. (7) must read
// div u = 1/dt - G/(dt G*), and in eq. (6) grad_s(1/rho) in the Marangoni term is
// grad_s(1/eta*); (9) itself is consistent. The Laplacian of G is eq. (12)'s pair Laplacian
// (SurfactantLaplacian::Pair, the default) or div_s(grad_s G), the supplement's composition
// (its wide stencil leaves checkerboard modes to the well-conditioned c0 term); lap_s T is
// eq. (12)'s Laplacian. s is the Marangoni amplification (MELP [Deng2022]: 1000). rho is
// uniform here, so grad_s(1/rho) = 0.
#pragma once

#include "core/buffer.h"
#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "film/film_params.h"
#include "linalg/krylov.h"
#include "linalg/multigrid.h"
#include "surface/open_edge.h"
#include "surface/operators.h"
#include "surface/pair_table.h"

namespace rime::film {

struct SurfactantParams {
    double dt = 1.0 / 30.0;            // s
    double gasConstant = 8.314462618;  // J/(mol K), Rbar
    double marangoniScale = 1.0;       // s: amplification of Rbar in gamma = gamma0 - s Rbar T G
    double density = 1000.0;           // kg/m^3, rho
    SurfactantLaplacian laplacian = SurfactantLaplacian::Pair;
    double kappa() const { return dt * 2.0 * gasConstant * marangoniScale / density; }
    // The film's, for a substep of dt.
    static SurfactantParams of(const FilmParams& p, double dt) {
        SurfactantParams s;
        s.dt = dt;
        s.gasConstant = p.gasConstant;
        s.marangoniScale = p.marangoniScale;
        s.density = p.density;
        s.laplacian = p.surfactantLaplacian;
        return s;
    }
};

class SurfactantSystem : public linalg::LinearOperator {
public:
    // `c` is the surface set's self context; fields are per target point. `pairs`: c's pair
    // table where the caller keeps one (the film builds E's with its geometry; it must outlive
    // this system), else this system builds its own.
    SurfactantSystem(core::Device d, const surface::OperatorContext& c,
                     core::Span<const float> gammaStar, core::Span<const float> thickness,
                     core::Span<const float> temperature, const SurfactantParams& params,
                     const surface::PairTable* pairs = nullptr);

    // y = A x.
    void apply(const core::Buffer<double>& x, core::Buffer<double>& y) const override;

    // rhs = div_s u* - 1/dt + (dt/rho) div_s f (uniform rho), from the
    // tangential velocity u* and tangential force density f (N/m^3) on the set.
    // With `images`, the divergences see the images across an open film's wire
    // (surface/open_edge.h).
    core::Buffer<double> rhs(core::Span<const core::Vec3f> velocity,
                             core::Span<const core::Vec3f> force,
                             const surface::WireImages* images = nullptr) const;

    linalg::KrylovResult solve(const core::Buffer<double>& rhs, core::Buffer<double>& gamma,
                               const linalg::KrylovOptions& options) const;

    // A's explicit entries, as apply() computes them: row i's off-diagonal entry for cached
    // pair k (source b) is b_i . grad W(i,b) a_b + k_i w_k, the diagonal c0_i minus their sum.
    // The pair Laplacian only (the composed one couples second neighbours).
    linalg::SparseMatrix matrix() const;
    // The same entries, into `values` (one per cached pair) and `diagonal` (one per row), both
    // reallocated on this system's device, as a view whose rows are the pair table's own
    // (borrowed, valid while this system lives): matrix() without copying the offsets and
    // columns, for a solve that keeps nothing.
    linalg::SparseMatrixView assemble(core::Buffer<double>& values,
                                      core::Buffer<double>& diagonal) const;

    int64_t size() const { return mC.targetCount; }
    const core::Buffer<double>& c0() const { return mC0; }
    const core::Buffer<core::Vec3d>& b() const { return mB; }
    const core::Buffer<double>& k() const { return mK; }

private:
    core::Device mDevice;
    surface::OperatorContext mC;
    SurfactantParams mParams;
    core::Buffer<double> mC0, mK;
    core::Buffer<core::Vec3d> mB;
    // The context's pair geometry (apply() runs two sums over it per product): the caller's
    // table, or this system's own.
    surface::PairTable mOwnPairs;
    const surface::PairTable* mCallerPairs = nullptr;
    const surface::PairTable& pairs() const { return mCallerPairs ? *mCallerPairs : mOwnPairs; }
    mutable core::Buffer<core::Vec3d> mGrad;  // scratch of apply() (the two-pass product only)
};

}  // namespace rime::film
