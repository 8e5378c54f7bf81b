// Compiled by nvcc in CUDA builds (every film/*.cpp is an XPU source).
#include "film/redistribute.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/warp.h"
#include "surface/kernel.h"
#include "surface/projection.h"
#include "linalg/small_linalg.h"

namespace rime::film {

using linalg::orthonormalBasis;
using surface::fitHeight;
using surface::HeightFit;
using surface::kFitWarpRows;
using surface::Neighborhood;
using surface::NeighborView;
using surface::OpenEdge;
using surface::QuinticKernel;

using core::Vec3f;

namespace {

// A point's number density and its gradient, summable by lanes.
struct DensityGradient {
    float density = 0.0f;
    Vec3f grad{};
    RIME_XPU_INLINE DensityGradient operator+(const DensityGradient& o) const {
        DensityGradient s;
        s.density = density + o.density;
        s.grad = grad + o.grad;
        return s;
    }
};

}  // namespace

void redistributeSurfacePoints(core::Device d, core::Span<const Vec3f> positions,
                               core::Span<const Vec3f> normals, const Neighborhood& self,
                               float spacing, float strength, float cap,
                               core::Span<const uint8_t> frozen, const OpenEdge& edge,
                               core::Span<Vec3f> out) {
    const int64_t n = positions.size();
    if (self.targetCount() != n || normals.size() != n || out.size() != n)
        throw Error("redistributeSurfacePoints: sizes do not match");
    const NeighborView nb = self.view();
    const float h = self.radius;
    const Vec3f* P = positions.data();
    const Vec3f* N = normals.data();
    Vec3f* o = out.data();
    const uint8_t* fz = frozen.size() == n ? frozen.data() : nullptr;
    const OpenEdge e = edge;
    // A warp per point on CUDA where the points are few (core::WarpRows, kFitWarpRows): the sums
    // split over the lanes, every lane then holding the same totals and fit; lane 0 writes.
    core::WarpRows(
        d, n,
        RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const Vec3f xa = P[i], na = N[i];
            if (fz && fz[i]) {
                if (lane == 0) o[i] = xa;
                return;  // the whole warp: i is the warp's
            }
            DensityGradient s;
            for (uint64_t k = nb.begin(i) + static_cast<uint64_t>(lane); k < nb.end(i);
                 k += static_cast<uint64_t>(lanes)) {
                const uint32_t j = nb.indices[k];
                if (dot(na, N[j]) < 0.2f) continue;  // the far side of a thin neck does not push
                const Vec3f dx = xa - P[j];
                const Vec3f t = dx - na * dot(dx, na);
                const float r = length(t);
                s.density += QuinticKernel::w2(r, h);
                if (r > 0.0f) s.grad += t * (QuinticKernel::dw2(r, h) / r);
                // The image across the wire of a free point near it (open_edge.h): the density
                // stays two-sided up to the wire, which then repels rather than attracts.
                Vec3f g;
                if (!e.mirror(P[j], h, &g)) continue;
                const Vec3f dg = xa - g;
                const Vec3f tg = dg - na * dot(dg, na);
                const float rg = length(tg);
                s.density += QuinticKernel::w2(rg, h);
                if (rg > 0.0f) s.grad += tg * (QuinticKernel::dw2(rg, h) / rg);
            }
            s = core::WarpSum(s, lanes);
            const float density = s.density;
            const Vec3f grad = s.grad;
            Vec3f shift = grad * (-strength * spacing * h / density);
            const float len = length(shift), maxLen = cap * spacing;
            if (len > maxLen) shift = shift * (maxLen / len);
            Vec3f t1, t2;
            orthonormalBasis(na, &t1, &t2);
            const HeightFit fit =
                fitHeight(xa, t1, t2, na, P, nb.indices, nb.begin(i), nb.end(i), h, lane, lanes);
            if (lane != 0) return;
            if (!fit.ok) {
                o[i] = xa;
                return;
            }
            const double u = dot(shift, t1) / h, v = dot(shift, t2) / h;
            const double dw = fit.height(u, v) - fit.height(0.0, 0.0);
            const Vec3f moved = xa + t1 * static_cast<float>(u * h) +
                                t2 * static_cast<float>(v * h) + na * static_cast<float>(dw * h);
            // Images fill the support only along a straight or gently curved wire; at a sharp
            // corner (the star's tips) the density stays one-sided. So no point is moved across
            // the wire, nor closer to it than half a spacing unless it moves away from it.
            if (e.kind != OpenEdge::Kind::None) {
                const Vec3f qa = e.nearest(xa), qm = e.nearest(moved);
                const float before = length(xa - qa), after = length(moved - qm);
                if (!e.inside(moved) || (after < 0.5f * spacing && after < before)) {
                    o[i] = xa;
                    return;
                }
            }
            o[i] = moved;
        },
        kFitWarpRows);
}

}  // namespace rime::film
