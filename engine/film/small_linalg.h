// Small dense linear algebra for per-particle fits, on either device:
// a symmetric 3x3 eigen-solve (cyclic Jacobi; PCA normals), a Cholesky
// solve of a small SPD system (least-squares height fits), and an
// orthonormal basis around a unit vector. Everything runs a fixed sequence
// of operations, so results are deterministic.
#pragma once

#include <cmath>

#include "core/vec.h"
#include "core/xpu.h"

namespace rime::film {

// Eigenvector of the smallest eigenvalue of the symmetric matrix
// [a00 a01 a02; a01 a11 a12; a02 a12 a22].
RIME_XPU_INLINE core::Vec3d smallestEigenvector(double a00, double a01, double a02, double a11,
                                                double a12, double a22) {
    double a[3][3] = {{a00, a01, a02}, {a01, a11, a12}, {a02, a12, a22}};
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int sweep = 0; sweep < 12; ++sweep) {
        const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if (off <= 1e-30 * diag || off == 0.0) break;
        for (int p = 0; p < 2; ++p) {
            for (int q = p + 1; q < 3; ++q) {
                if (a[p][q] == 0.0) continue;
                // Rotation that zeroes a[p][q] (Golub & Van Loan, sym. Schur).
                const double tau = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                const double t = (tau >= 0.0 ? 1.0 : -1.0) / (fabs(tau) + sqrt(1.0 + tau * tau));
                const double c = 1.0 / sqrt(1.0 + t * t), s = t * c;
                for (int k = 0; k < 3; ++k) {  // A <- A J
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) {  // A <- J^T A
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {  // V <- V J
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    int m = 0;
    if (a[1][1] < a[m][m]) m = 1;
    if (a[2][2] < a[m][m]) m = 2;
    return {v[0][m], v[1][m], v[2][m]};
}

// Solves A x = b for symmetric positive definite A (n <= 6, row-major n x n,
// overwritten). Returns false when A is not numerically positive definite.
template <int N>
RIME_XPU_INLINE bool choleskySolve(double (&A)[N][N], double (&b)[N]) {
    for (int j = 0; j < N; ++j) {
        double d = A[j][j];
        for (int k = 0; k < j; ++k) d -= A[j][k] * A[j][k];
        if (!(d > 1e-14 * (A[j][j] > 0 ? A[j][j] : 1.0))) return false;
        A[j][j] = sqrt(d);
        for (int i = j + 1; i < N; ++i) {
            double s = A[i][j];
            for (int k = 0; k < j; ++k) s -= A[i][k] * A[j][k];
            A[i][j] = s / A[j][j];
        }
    }
    for (int i = 0; i < N; ++i) {  // L y = b
        double s = b[i];
        for (int k = 0; k < i; ++k) s -= A[i][k] * b[k];
        b[i] = s / A[i][i];
    }
    for (int i = N - 1; i >= 0; --i) {  // L^T x = y
        double s = b[i];
        for (int k = i + 1; k < N; ++k) s -= A[k][i] * b[k];
        b[i] = s / A[i][i];
    }
    return true;
}

// Unit tangents t1, t2 with (t1, t2, n) right-handed, continuous except
// across n.z = 0 sign changes (Duff et al. 2017, "Building an orthonormal
// basis, revisited").
RIME_XPU_INLINE void orthonormalBasis(const core::Vec3f& n, core::Vec3f* t1, core::Vec3f* t2) {
    const float sign = n.z >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    *t1 = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
    *t2 = {b, sign + n.y * n.y * a, -n.y};
}

}  // namespace rime::film
