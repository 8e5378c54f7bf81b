// Compiled by nvcc in CUDA builds (every surface/*.cpp is an XPU source).
#include "surface/open_edge.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/warp.h"
#include "surface/kernel.h"

namespace rime::surface {

using core::Vec3f;

void mirroredAreas(core::Device d, core::Span<const Vec3f> positions,
                   core::Span<const Vec3f> normals, const Neighborhood& self, const OpenEdge& edge,
                   core::Span<float> area) {
    const int64_t n = positions.size();
    if (self.targetCount() != n || normals.size() != n || area.size() != n)
        throw Error("mirroredAreas: sizes do not match");
    const NeighborView nb = self.view();
    const float h = self.radius;
    const Vec3f* P = positions.data();
    const Vec3f* N = normals.data();
    float* out = area.data();
    const OpenEdge e = edge;
    core::WarpRows(
        d, n, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const Vec3f xa = P[i], na = N[i];
            float density = 0.0f;
            for (uint64_t k = nb.begin(i) + static_cast<uint64_t>(lane); k < nb.end(i);
                 k += static_cast<uint64_t>(lanes)) {
                const uint32_t j = nb.indices[k];
                const Vec3f dx = xa - P[j];
                density += QuinticKernel::w2(length(dx - na * dot(dx, na)), h);
                Vec3f g;
                if (!e.mirror(P[j], h, &g)) continue;
                const Vec3f dg = xa - g;
                density += QuinticKernel::w2(length(dg - na * dot(dg, na)), h);
            }
            density = core::WarpSum(density, lanes);
            if (lane == 0) out[i] = 1.0f / density;
        });
}

void mirroredDivergence(core::Device d, const OperatorContext& c, const WireImages& images,
                        core::Span<const Vec3f> w, core::Span<float> out) {
    if (w.size() != c.targetCount || out.size() != c.targetCount ||
        images.area.size() != c.targetCount)
        throw Error("mirroredDivergence: sizes do not match");
    const OpenEdge e = images.edge;
    const float* area = images.area.data();
    const Vec3f* v = w.data();
    float* o = out.data();
    core::WarpRows(
        d, c.targetCount, RIME_XPU_LAMBDA(int64_t i, int lane, int lanes) {
            const float div = mirroredDivergenceAt<float>(c, e, area, i, v[i], v, lane, lanes);
            if (lane == 0) o[i] = div;
        });
}

}  // namespace rime::surface
