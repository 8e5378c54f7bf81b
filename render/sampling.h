// Warps from the unit square to directions and points, with their densities, and the MIS
// power heuristic (Veach 1997, β = 2). Frames: local z is the surface normal.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/vec.h"

namespace rime::render {

using core::Vec3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvPi = 1.0 / kPi;

// An orthonormal basis around unit n (Duff et al. 2017, branchless and continuous).
struct Frame {
    Vec3d s, t, n;
    explicit Frame(const Vec3d& normal) : n(normal) {
        const double sign = std::copysign(1.0, n.z);
        const double a = -1.0 / (sign + n.z);
        const double b = n.x * n.y * a;
        s = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
        t = {b, sign + n.y * n.y * a, -n.y};
    }
    Vec3d toWorld(const Vec3d& v) const { return s * v.x + t * v.y + n * v.z; }
    Vec3d toLocal(const Vec3d& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
};

// Shirley–Chiu concentric map: area-preserving, low distortion, used for the lens.
inline void concentricDisk(double u1, double u2, double& x, double& y) {
    const double a = 2 * u1 - 1, b = 2 * u2 - 1;
    if (a == 0 && b == 0) {
        x = y = 0;
        return;
    }
    double r, phi;
    if (std::abs(a) > std::abs(b)) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = kPi / 2 - (kPi / 4) * (a / b);
    }
    x = r * std::cos(phi);
    y = r * std::sin(phi);
}

// Cosine-weighted hemisphere about +z; pdf = cos θ / π.
inline Vec3d cosineHemisphere(double u1, double u2) {
    double x, y;
    concentricDisk(u1, u2, x, y);
    return {x, y, std::sqrt(std::max(0.0, 1 - x * x - y * y))};
}

// Uniform direction on the sphere; pdf = 1 / 4π.
inline Vec3d uniformSphere(double u1, double u2) {
    const double z = 1 - 2 * u1;
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const double phi = 2 * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// Uniform direction in the cone about +z with cos θ >= cosMax; pdf = 1 / (2π(1 − cosMax)).
inline Vec3d uniformCone(double u1, double u2, double cosMax) {
    const double cosT = 1 - u1 * (1 - cosMax);
    const double sinT = std::sqrt(std::max(0.0, 1 - cosT * cosT));
    const double phi = 2 * kPi * u2;
    return {sinT * std::cos(phi), sinT * std::sin(phi), cosT};
}

// Uniform barycentrics on a triangle (b0, b1); b2 = 1 − b0 − b1.
inline void uniformTriangle(double u1, double u2, double& b0, double& b1) {
    const double su = std::sqrt(u1);
    b0 = 1 - su;
    b1 = u2 * su;
}

inline double powerHeuristic(double fPdf, double gPdf) {
    const double f = fPdf * fPdf, g = gPdf * gPdf;
    return f + g > 0 ? f / (f + g) : 0;
}

}  // namespace rime::render
