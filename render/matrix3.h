// A 3×3 matrix for colour-space conversions, usable from XPU code (row-major; m[row][col]).
#pragma once

#include "core/vec.h"
#include "core/xpu.h"

namespace rime::render {

using core::Vec3d;  // XYZ triples and colour-space vectors

struct Matrix3 {
    double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

    RIME_XPU_INLINE Vec3d operator*(const Vec3d& v) const {
        return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
                m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
    }
    RIME_XPU_INLINE Matrix3 operator*(const Matrix3& o) const {
        Matrix3 r;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                r.m[i][j] = m[i][0] * o.m[0][j] + m[i][1] * o.m[1][j] + m[i][2] * o.m[2][j];
            }
        }
        return r;
    }
};

RIME_XPU_INLINE Matrix3 diagonal(const Vec3d& d) {
    Matrix3 r;
    r.m[0][0] = d.x;
    r.m[1][1] = d.y;
    r.m[2][2] = d.z;
    return r;
}

// Inverse by the adjugate; throws rime::InputError for a (numerically) singular matrix.
Matrix3 inverse(const Matrix3& a);

}  // namespace rime::render
