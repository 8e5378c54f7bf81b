// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations, on either device:
// exact to round-off and a fixed sequence of operations (deterministic), robust where
// eigenvalues are close or equal (uniaxial Q tensors, PCA of flat neighbourhoods). Shared by
// the film's frames (PCA normals), the granular directors and the renderer's glyph axes.
#pragma once

#include <cmath>

#include "core/xpu.h"

namespace rime::core {

// `a` is read as symmetric (its upper triangle is used and mirrored). On return `values` are in
// descending order and `vectors[r][k]` is component r of the unit eigenvector of values[k] (the
// columns form a rotation or a reflection).
RIME_XPU_INLINE void symmetricEigen3(const double (&a)[3][3], double (&values)[3],
                                     double (&vectors)[3][3]) {
    double m[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = r <= c ? a[r][c] : a[c][r];
    for (int sweep = 0; sweep < 50; ++sweep) {
        const double off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
        const double diag = m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2];
        if (off <= 1e-30 * diag || off == 0.0) break;
        for (int p = 0; p < 2; ++p) {
            for (int q = p + 1; q < 3; ++q) {
                if (m[p][q] == 0.0) continue;
                // The rotation that zeroes m[p][q], in the stable small-angle form (Golub & Van
                // Loan's symmetric Schur decomposition).
                const double theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
                const double t =
                    (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                const double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; ++k) {  // M <- M J
                    const double mkp = m[k][p], mkq = m[k][q];
                    m[k][p] = c * mkp - s * mkq;
                    m[k][q] = s * mkp + c * mkq;
                }
                for (int k = 0; k < 3; ++k) {  // M <- J^T M
                    const double mpk = m[p][k], mqk = m[q][k];
                    m[p][k] = c * mpk - s * mqk;
                    m[q][k] = s * mpk + c * mqk;
                }
                for (int k = 0; k < 3; ++k) {  // V <- V J
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    // Descending order by a fixed comparison network (no std::sort on the device); ties keep
    // their index order.
    int order[3] = {0, 1, 2};
    auto swapIf = [&](int i, int j) {
        if (m[order[j]][order[j]] > m[order[i]][order[i]]) {
            const int t = order[i];
            order[i] = order[j];
            order[j] = t;
        }
    };
    swapIf(0, 1);
    swapIf(1, 2);
    swapIf(0, 1);
    for (int k = 0; k < 3; ++k) {
        values[k] = m[order[k]][order[k]];
        for (int r = 0; r < 3; ++r) vectors[r][k] = v[r][order[k]];
    }
}

}  // namespace rime::core
