// Keeping points on the surface that E defines: a weighted least-squares quadric (MLS) height
// field w(u, v) = a u^2 + b uv + c v^2 + d u + e v + f fitted to the E points near a point, in
// the point's own tangent frame (MELP's Nearest_Geometry_KNN with MLS<2,2>; here over the cached
// E neighbourhood with 3-D quintic weights instead of 10 nearest points).
#pragma once

#include <cmath>

#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "core/xpu.h"
#include "film/kernel.h"
#include "film/neighborhood.h"
#include "film/small_linalg.h"

namespace rime::film {

// Coefficients of the fitted height field, in units of h (u, v, w all divided by h).
struct HeightFit {
    double c[6] = {};  // a, b, c, d, e, f
    bool ok = false;
    RIME_XPU_INLINE double height(double u, double v) const {
        return c[0] * u * u + c[1] * u * v + c[2] * v * v + c[3] * u + c[4] * v + c[5];
    }
    RIME_XPU_INLINE double slopeU(double u, double v) const { return 2.0 * c[0] * u + c[1] * v + c[3]; }
    RIME_XPU_INLINE double slopeV(double u, double v) const { return c[1] * u + 2.0 * c[2] * v + c[4]; }
};

// Fits w over the neighbours list[begin, end) of `points` around x0 in the frame (t1, t2, n).
RIME_XPU_INLINE HeightFit fitHeight(const core::Vec3f& x0, const core::Vec3f& t1, const core::Vec3f& t2,
                                    const core::Vec3f& n, const core::Vec3f* points, const uint32_t* list,
                                    uint64_t begin, uint64_t end, float h) {
    double A[6][6] = {};
    double b[6] = {};
    int count = 0;
    const double ih = 1.0 / h;
    for (uint64_t k = begin; k < end; ++k) {
        const core::Vec3f d = points[list[k]] - x0;
        const double w = QuinticKernel::shape(length(d) / h);
        if (w <= 0.0) continue;
        const double u = dot(d, t1) * ih, v = dot(d, t2) * ih, z = dot(d, n) * ih;
        const double phi[6] = {u * u, u * v, v * v, u, v, 1.0};
        for (int r = 0; r < 6; ++r) {
            for (int c = 0; c <= r; ++c) A[r][c] += w * phi[r] * phi[c];
            b[r] += w * phi[r] * z;
        }
        ++count;
    }
    for (int r = 0; r < 6; ++r)
        for (int c = r + 1; c < 6; ++c) A[r][c] = A[c][r];
    HeightFit fit;
    if (count >= 6 && choleskySolve<6>(A, b)) {
        for (int r = 0; r < 6; ++r) fit.c[r] = b[r];
        fit.ok = true;
    }
    return fit;
}

// Moves every point onto the E surface: in the frame of its normal (an orientation hint on
// entry), x += w(0,0) n, and the normal becomes the fitted surface's there. Two passes (the
// second in the refined frame). Points whose fit fails (fewer than 6 E neighbours) stay.
// `pointToE` lists each point's E neighbours (its radius is the fit's h).
// Points with pinned[i] != 0 (fixed boundaries) stay; `pinned` may be empty.
void projectOntoSurface(core::Device d, core::Span<core::Vec3f> points, core::Span<core::Vec3f> normals,
                        core::Span<const core::Vec3f> ePositions, const Neighborhood& pointToE,
                        core::Span<const uint8_t> pinned = {});

}  // namespace rime::film
