// The wire of an open film (the catenoid's rings, the dome's foot, the star's frame) and the
// mirror images of the film's points across it. Near the wire a point's kernel support reaches
// past the film's edge, where there are no particles: its number density is one-sided, and a
// difference-form divergence keeps a spurious term -w_A . sum_B a_B gradW(A,B). Each free point
// within h of the wire is reflected through its foot on the wire (x -> 2q - x: on a ring, its
// nearest ring point; on the frame, its foot on the nearest edge's line), which continues the
// film's tangent plane across the wire and fills the missing part of the support. The density is
// then two-sided up to the wire. A velocity reflected with its sign reversed (the wire holds the
// film: v = 0 there) is the velocity field's linear continuation, so the divergence is
// consistent up to the wire, and so is the velocity that L gathers from E (transfer.h). Pinned
// points lie on the wire and are their own images. One reflection fills the support only where
// the wire is straight on the scale of h: near a sharp corner (the star's tips) part of the
// one-sided density remains.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/device.h"
#include "core/span.h"
#include "core/vec.h"
#include "core/xpu.h"
#include "core/warp.h"
#include "surface/kernel.h"
#include "surface/neighborhood.h"
#include "surface/operators.h"

namespace rime::surface {

struct OpenEdge {
    enum class Kind : uint8_t { None, Rings, Foot, Frame };
    static constexpr int kCorners = 10;
    Kind kind = Kind::None;
    core::Vec3f center{};
    float radius = 0.0f;                       // rings and foot: the circle's radius
    float halfHeight = 0.0f;                   // rings: at center.z -+ halfHeight
    float x[kCorners] = {}, y[kCorners] = {};  // frame: the outline, relative to center

    // The frame's edge nearest p (its index k, from corner k to k + 1) and p's foot on it.
    RIME_XPU_INLINE int nearestEdge(const core::Vec3f& p, core::Vec3f* foot) const {
        const float dx = p.x - center.x, dy = p.y - center.y;
        float best = 3.4e38f, bx = dx, by = dy;
        int edge = 0;
        for (int k = 0; k < kCorners; ++k) {
            const int j = (k + 1) % kCorners;
            const float ax = x[k], ay = y[k], ex = x[j] - ax, ey = y[j] - ay;
            float t = ((dx - ax) * ex + (dy - ay) * ey) / (ex * ex + ey * ey);
            t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
            const float qx = ax + t * ex, qy = ay + t * ey;
            const float d2 = (dx - qx) * (dx - qx) + (dy - qy) * (dy - qy);
            if (d2 < best) best = d2, bx = qx, by = qy, edge = k;
        }
        *foot = {center.x + bx, center.y + by, center.z};
        return edge;
    }

    // The wire's point nearest p (rings: the nearer ring's point at p's azimuth).
    RIME_XPU_INLINE core::Vec3f nearest(const core::Vec3f& p) const {
        if (kind == Kind::Frame) {
            core::Vec3f q;
            nearestEdge(p, &q);
            return q;
        }
        const float dx = p.x - center.x, dy = p.y - center.y;
        const float rho = sqrtf(dx * dx + dy * dy);
        const float s = rho > 0.0f ? radius / rho : 0.0f;
        float z = center.z;
        if (kind == Kind::Rings) z += p.z >= center.z ? halfHeight : -halfHeight;
        return {center.x + dx * s, center.y + dy * s, z};
    }

    // Whether p lies on the film's side of the wire (frame: inside the outline in the plane;
    // rings: between them; foot: above the ground).
    RIME_XPU_INLINE bool inside(const core::Vec3f& p) const {
        if (kind == Kind::Rings) return fabsf(p.z - center.z) < halfHeight;
        if (kind == Kind::Foot) return p.z > center.z;
        if (kind != Kind::Frame) return true;
        const float px = p.x - center.x, py = p.y - center.y;
        bool in = false;
        for (int k = 0; k < kCorners; ++k) {
            const int j = (k + 1) % kCorners;
            if ((y[k] > py) != (y[j] > py) &&
                px < x[k] + (py - y[k]) * (x[j] - x[k]) / (y[j] - y[k]))
                in = !in;
        }
        return in;
    }

    // The image of p through its nearest wire point, if p lies on the film's side within
    // `reach` of the wire, not on it, and the image falls outside the film.
    RIME_XPU_INLINE bool mirror(const core::Vec3f& p, float reach, core::Vec3f* image) const {
        if (kind == Kind::None) return false;
        core::Vec3f q;
        int edge = -1;
        if (kind == Kind::Frame) {
            // Through the foot on the nearest edge's line, not on the segment: near a notch
            // each half of the empty wedge then takes the images of one edge's side, once (an
            // image must lie nearest to the edge it was reflected in).
            core::Vec3f onSegment;
            edge = nearestEdge(p, &onSegment);
            const int j = (edge + 1) % kCorners;
            const float ex = x[j] - x[edge], ey = y[j] - y[edge];
            const float t = ((p.x - center.x - x[edge]) * ex + (p.y - center.y - y[edge]) * ey) /
                            (ex * ex + ey * ey);
            q = {center.x + x[edge] + t * ex, center.y + y[edge] + t * ey, center.z};
        } else {
            q = nearest(p);
        }
        const core::Vec3f d = p - q;
        const float d2 = dot(d, d);
        // A point on the wire (a pinned one) is its own image.
        if (!(d2 < reach * reach) || d2 < 1e-8f * reach * reach) return false;
        if (!inside(p)) return false;
        const core::Vec3f g = q - d;
        if (inside(g)) return false;
        if (kind == Kind::Frame) {
            core::Vec3f onSegment;
            if (nearestEdge(g, &onSegment) != edge) return false;
        }
        *image = g;
        return true;
    }
};

// The wire and E's areas with the images in their sums (mirroredAreas), for the operators below.
struct WireImages {
    OpenEdge edge;
    core::Span<const float> area;
};

// E's areas 1 / sum W-bar (geometry.h's computeAreas) with the images of the points within h
// of the wire in the sums: a point next to the wire gets the area of one inside the film.
void mirroredAreas(core::Device d, core::Span<const core::Vec3f> positions,
                   core::Span<const core::Vec3f> normals, const Neighborhood& self,
                   const OpenEdge& edge, core::Span<float> area);

// Eq. (12)'s divergence of w at target i of a self context c (operators.h's divergenceAt) with
// the images of c's sources in the sums, each carrying -w_B, B's normal and `area`.
template <typename T>
RIME_XPU_INLINE T mirroredDivergenceAt(const OperatorContext& c, const OpenEdge& edge,
                                       const float* area, int64_t i, const core::Vec3<T>& wa,
                                       const core::Vec3<T>* w, int lane = 0, int lanes = 1) {
    const core::Vec3f xa = c.targetP[i], na = c.targetN[i];
    T div = 0;
    auto pair = [&](const core::Vec3f& xb, const core::Vec3<T>& wb, const core::Vec3f& nbf,
                    float ab) {
        if (dot(na, nbf) < c.minNormalDot) return;
        const core::Vec3f dx = xa - xb;
        const core::Vec3f t = dx - na * dot(dx, na);
        const float r = length(t);
        if (!(r > 0.0f)) return;
        const float dw = QuinticKernel::dw2(r, c.radius);
        if (dw == 0.0f) return;
        const core::Vec3f gw = t * (dw / r);
        const core::Vec3<T> nb{nbf.x, nbf.y, nbf.z};
        core::Vec3<T> dv = wb - wa;
        dv -= nb * dot(dv, nb);
        div += static_cast<T>(ab) * (dv.x * gw.x + dv.y * gw.y + dv.z * gw.z);
    };
    for (uint64_t k = c.neighbors.begin(i) + static_cast<uint64_t>(lane); k < c.neighbors.end(i);
         k += static_cast<uint64_t>(lanes)) {
        const uint32_t b = c.neighbors.indices[k];
        pair(c.source.P[b], w[b], c.source.N[b], area[b]);
        core::Vec3f g;
        if (edge.mirror(c.source.P[b], c.radius, &g)) pair(g, w[b] * T(-1), c.source.N[b], area[b]);
    }
    return core::WarpSum(div, lanes);
}

// mirroredDivergenceAt over every target of the self context c.
void mirroredDivergence(core::Device d, const OperatorContext& c, const WireImages& images,
                        core::Span<const core::Vec3f> w, core::Span<float> out);

}  // namespace rime::surface
