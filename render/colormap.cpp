#include "render/colormap.h"

#include <algorithm>

#include "render/colour.h"

namespace rime::render {

namespace {

// Chebyshev coefficients c_k (R, G, B) of viridis(t) = Σ c_k T_k(2t − 1), fitted by least
// squares to matplotlib's 256-entry table (see colormap.h).
constexpr double kViridis[15][3] = {
    {0.408685303, 0.518721142, 0.375889699},
    {0.29831589, 0.454668502, -0.146720652},
    {0.254973645, -0.0573709758, -0.170658126},
    {0.0802211112, -0.0048518759, 0.0211424205},
    {-0.0331615251, -0.00846997684, 0.0148292236},
    {-0.0196831763, 0.000751235251, 0.0288197857},
    {-0.00178314534, 0.00214133304, 0.0146767892},
    {0.0065440167, 0.000842709253, 0.00487351003},
    {0.00208256026, -0.000325864931, 0.00413135579},
    {-0.003684529, 0.00011329123, 0.00119996665},
    {-0.00144519426, 0.000181636653, -0.000715381655},
    {0.00173786127, -0.000294459358, -0.000934545222},
    {0.000889558609, 0.000249351145, -0.00107654441},
    {-0.000761377733, -0.000196634733, -0.000755849306},
    {-0.000743431746, 0.000166170398, -0.000524751284},
};

}  // namespace

Spectrum viridisSrgb(double t) {
    const double x = 2 * std::clamp(t, 0.0, 1.0) - 1;
    double out[3];
    for (int c = 0; c < 3; ++c) {
        // Clenshaw's recurrence for Σ c_k T_k(x).
        double b1 = 0, b2 = 0;
        for (int k = 14; k >= 1; --k) {
            const double b0 = 2 * x * b1 - b2 + kViridis[k][c];
            b2 = b1;
            b1 = b0;
        }
        out[c] = std::clamp(x * b1 - b2 + kViridis[0][c], 0.0, 1.0);
    }
    return {out[0], out[1], out[2]};
}

Spectrum viridisLinear(double t) {
    const Spectrum s = viridisSrgb(t);
    return {srgbDecode(s.r), srgbDecode(s.g), srgbDecode(s.b)};
}

}  // namespace rime::render
