// Compiled by nvcc in CUDA builds (every film/*.cpp is an XPU source).
#include "film/lagrangian_spreading.h"

#include "core/error.h"
#include "core/parallel.h"
#include "surface/kernel.h"
#include "surface/operators.h"

namespace rime::film {

using core::Vec3d;
using core::Vec3f;
using surface::Attr;
using surface::NeighborView;
using surface::QuinticKernel;

void spreadLagrangian(core::Device d, const surface::ParticleSet& e,
                      const surface::Neighborhood& eSelf, const surface::Neighborhood& eToL,
                      const surface::Neighborhood& lToE, surface::ParticleSet& l,
                      core::Span<const uint8_t> lPinned, const surface::OpenEdge& edge,
                      double diffusivity, double dt, double cap, double spacingE,
                      core::Span<float> scratch) {
    const int64_t ne = e.size(), nl = l.size();
    if (scratch.size() != ne || eToL.targetCount() != ne || lToE.targetCount() != nl)
        throw Error("spreadLagrangian: sizes do not match");
    const Vec3f* xe = e.data<Attr::Position>();
    const Vec3f* ne_ = e.data<Attr::Normal>();
    Vec3f* xl = l.data<Attr::Position>();
    const Vec3f* nl_ = l.data<Attr::Normal>();
    const float* al = l.data<Attr::Area>();
    const uint8_t* pin = lPinned.size() == nl ? lPinned.data() : nullptr;
    const NeighborView el = eToL.view(), le = lToE.view();
    const float h = eSelf.radius, hl = lToE.radius;
    float* c = scratch.data();
    // 1. L's coverage at each E point.
    core::ParallelFor(
        d, ne, RIME_XPU_LAMBDA(int64_t i) {
            const Vec3f n = ne_[i];
            double s = 0.0;
            for (uint64_t k = el.begin(i); k < el.end(i); ++k) {
                const uint32_t j = el.indices[k];
                Vec3f t = xl[j] - xe[i];
                t -= n * dot(t, n);
                s += static_cast<double>(al[j]) * QuinticKernel::w2(length(t), h);
            }
            c[i] = static_cast<float>(s);
        });
    // 2. Its gradient on E, eq. (12).
    core::Buffer<Vec3f> grad(d, ne);
    Vec3f* g = grad.data();
    const surface::OperatorContext ctx = surface::selfContext(e, eSelf);
    core::ParallelFor(
        d, ne, RIME_XPU_LAMBDA(int64_t i) {
            const core::Vec3<float> gi = surface::gradientAt<float>(ctx, i, c[i], c);
            g[i] = c[i] > 0.0f ? gi * (1.0f / c[i]) : Vec3f{};
        });
    // 3. Shepard-averaged to L, and the shift in L's tangent plane.
    const float scale = static_cast<float>(diffusivity * dt);
    const float maxShift = static_cast<float>(cap * spacingE);
    const surface::OpenEdge wireEdge = edge;  // by value into the kernel
    const bool wire = edge.kind != surface::OpenEdge::Kind::None;
    core::ParallelFor(
        d, nl, RIME_XPU_LAMBDA(int64_t i) {
            if (pin && pin[i]) return;
            if (wire && length(wireEdge.nearest(xl[i]) - xl[i]) < h) return;
            Vec3d s{};
            double sw = 0.0;
            for (uint64_t k = le.begin(i); k < le.end(i); ++k) {
                const uint32_t j = le.indices[k];
                const double w = QuinticKernel::w3(length(xl[i] - xe[j]), hl);
                s += Vec3d{g[j].x * w, g[j].y * w, g[j].z * w};
                sw += w;
            }
            if (sw <= 0.0) return;
            const Vec3f n = nl_[i];
            Vec3f shift{static_cast<float>(s.x / sw), static_cast<float>(s.y / sw),
                        static_cast<float>(s.z / sw)};
            shift = (shift - n * dot(shift, n)) * -scale;
            const float len = length(shift);
            if (len > maxShift) shift = shift * (maxShift / len);
            xl[i] += shift;
        });
}

}  // namespace rime::film
