// The weighted least-squares quadric height field w(u, v) = a u² + b uv + c v² + d u + e v + f
// of a point set about a point x0, in a given frame (t1, t2, n), coordinates in units of the
// support h, with 3-D quintic weights: the local surface fit behind E's normals and curvature
// (geometry.cpp), the projection of L onto E (projection.h), E's redistribution and the render
// surface's vertices (film_surface.cpp). One function, so that all of them see one surface.
#pragma once

#include <cstdint>

#include "core/vec.h"
#include "core/xpu.h"
#include "film/kernel.h"
#include "film/small_linalg.h"

namespace rime::film {

// Coefficients of the fitted height field, in units of h (u, v, w all divided by h).
struct HeightFit {
    double c[6] = {};  // a, b, c, d, e, f
    bool ok = false;
    double weightedHeight = 0;  // sum of w z over the neighbours (with the weight sum: the
                                // mean height, a plane fallback where the fit fails)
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
    double sz = 0;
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
        sz += w * z;
        ++count;
    }
    for (int r = 0; r < 6; ++r)
        for (int c = r + 1; c < 6; ++c) A[r][c] = A[c][r];
    HeightFit fit;
    fit.weightedHeight = sz;
    if (count >= 6 && choleskySolve<6>(A, b)) {
        for (int r = 0; r < 6; ++r) fit.c[r] = b[r];
        fit.ok = true;
    }
    return fit;
}

}  // namespace rime::film
