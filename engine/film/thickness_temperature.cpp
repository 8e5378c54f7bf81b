// The material update of L: eq. (3) for the thickness [Liu2025Supp, eq. 3], the relaxation toward
// E's thickness of MELP [Deng2022], and the temperature's relaxation to the ambient field.
// Compiled by nvcc in CUDA builds.
#include "film/thickness_temperature.h"

#include <cmath>

#include "core/parallel.h"
#include "core/reduce_ops.h"
#include "film/film_solver.h"
#include "linalg/small_linalg.h"
#include "surface/kernel.h"

namespace rime::film {

using core::Vec3f;
using linalg::orthonormalBasis;
using surface::Attr;
using surface::Neighborhood;
using surface::NeighborView;
using surface::ParticleSet;
using surface::QuinticKernel;

// Initial L amounts from the film's thickness and concentration and each particle's area.
void initialiseL(core::Device d, ParticleSet& l, FilmParams p, double eta, double conc) {
    const Vec3f* x = l.data<Attr::Position>();
    const float* a = l.data<Attr::Area>();
    float* V = l.data<Attr::Volume>();
    float* S = l.data<Attr::Surfactant>();
    float* h = l.data<Attr::Thickness>();
    float* T = l.data<Attr::Temperature>();
    core::ParallelFor(
        d, l.size(), RIME_XPU_LAMBDA(int64_t i) {
            V[i] = static_cast<float>(eta * a[i]);
            S[i] = static_cast<float>(conc * a[i]);
            h[i] = static_cast<float>(eta);
            T[i] = static_cast<float>(ambientTemperature(p, x[i]));
        });
}

// Gamma on L: surfactant / area, with L's area = volume / thickness.
void lConcentration(core::Device d, const ParticleSet& l, float* out) {
    const float* S = l.data<Attr::Surfactant>();
    const float* V = l.data<Attr::Volume>();
    const float* eta = l.data<Attr::Thickness>();
    core::ParallelFor(
        d, l.size(), RIME_XPU_LAMBDA(int64_t i) { out[i] = S[i] * eta[i] / V[i]; });
}

// Eq. (3) on L, d eta/dt = -eta div_s v, implicit: eta /= 1 + dt div. div_s v is the Shepard
// average over L's E neighbours of divE (eq. (12)'s divergence of E's velocity, normal motion
// included), or, with divE null, t1.C t1 + t2.C t2 (the APIC matrix is the fitted velocity
// gradient in L's tangent plane). Then MELP's relaxation toward E's thickness at L (Shepard
// over the same neighbours) and the temperature relaxation. max |div_s v| into *maxDilation
// (resident on d: read with the substep's other scalars).
void updateThicknessAndTemperature(core::Device d, ParticleSet& l, const ParticleSet& e,
                                   const float* etaE, const float* divE, const Neighborhood& lToE,
                                   FilmParams p, double dt, double* maxDilation,
                                   const Vec3f* ambientShift) {
    const NeighborView nb = lToE.view();
    const float h = lToE.radius;
    const Vec3f* xl = l.data<Attr::Position>();
    const Vec3f* nl = l.data<Attr::Normal>();
    const Vec3f* cx = l.data<Attr::AffineX>();
    const Vec3f* cy = l.data<Attr::AffineY>();
    const Vec3f* cz = l.data<Attr::AffineZ>();
    float* eta = l.data<Attr::Thickness>();
    float* T = l.data<Attr::Temperature>();
    const Vec3f* xe = e.data<Attr::Position>();
    const double relax = 1.0 - exp(-p.thicknessRelaxationRate * dt);
    const double tRelax = 1.0 - exp(-p.temperatureRelaxationRate * dt);
    core::ReduceInto(
        d, l.size(), 0.0,
        RIME_XPU_LAMBDA(int64_t i)->double {
            double sw = 0.0, se = 0.0, sd = 0.0;
            const uint64_t end = nb.end(i);
            RIME_UNROLL(4)  // a thread per L point on CUDA
            for (uint64_t k = nb.begin(i); k < end; ++k) {
                const uint32_t j = nb.indices[k];
                const double w = QuinticKernel::w3(length(xl[i] - xe[j]), h);
                sw += w;
                se += w * etaE[j];
                if (divE) sd += w * divE[j];
            }
            double div = 0.0;
            if (divE) {
                div = sw > 0.0 ? sd / sw : 0.0;
            } else {
                Vec3f t1, t2;
                orthonormalBasis(nl[i], &t1, &t2);
                const Vec3f ct1{dot(cx[i], t1), dot(cy[i], t1), dot(cz[i], t1)};
                const Vec3f ct2{dot(cx[i], t2), dot(cy[i], t2), dot(cz[i], t2)};
                div = dot(t1, ct1) + dot(t2, ct2);
            }
            double next = eta[i] / (1.0 + dt * div);
            if (sw > 0.0) next += relax * (se / sw - next);
            eta[i] = static_cast<float>(next);
            const double target =
                ambientTemperature(p, ambientShift ? xl[i] - *ambientShift : xl[i]);
            T[i] = static_cast<float>(T[i] + tRelax * (target - T[i]));
            return fabs(div);
        },
        core::MaxD{}, maxDilation);
}

// L area = volume / thickness: the area its liquid covers (pscale for caches).
void lAreas(core::Device d, ParticleSet& l) {
    const float* V = l.data<Attr::Volume>();
    const float* eta = l.data<Attr::Thickness>();
    float* A = l.data<Attr::Area>();
    core::ParallelFor(
        d, l.size(), RIME_XPU_LAMBDA(int64_t i) { A[i] = V[i] / eta[i]; });
}

}  // namespace rime::film
