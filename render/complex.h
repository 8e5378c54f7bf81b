// A minimal complex number for XPU code. std::complex is not usable in CUDA device code, and the
// thin-film Airy sum only needs + - * /, magnitude and a unit phasor.
#pragma once

#include <cmath>

#include "core/xpu.h"

namespace rime::render {

struct Complex {
    double re = 0, im = 0;

    RIME_XPU_INLINE Complex operator+(const Complex& o) const { return {re + o.re, im + o.im}; }
    RIME_XPU_INLINE Complex operator-(const Complex& o) const { return {re - o.re, im - o.im}; }
    RIME_XPU_INLINE Complex operator*(const Complex& o) const {
        return {re * o.re - im * o.im, re * o.im + im * o.re};
    }
    RIME_XPU_INLINE Complex operator*(double s) const { return {re * s, im * s}; }
    RIME_XPU_INLINE Complex operator/(const Complex& o) const {
        // Smith's algorithm: avoids overflow/underflow of |o|² for very large or small divisors.
        if (std::fabs(o.re) >= std::fabs(o.im)) {
            const double q = o.im / o.re, den = o.re + o.im * q;
            return {(re + im * q) / den, (im - re * q) / den};
        }
        const double q = o.re / o.im, den = o.re * q + o.im;
        return {(re * q + im) / den, (im * q - re) / den};
    }
};

RIME_XPU_INLINE double norm2(const Complex& z) { return z.re * z.re + z.im * z.im; }

// e^{i·phase}·e^{-decay}: the round-trip factor of a film layer (decay > 0 when evanescent).
RIME_XPU_INLINE Complex expI(double phase, double decay) {
    const double m = std::exp(-decay);
    return {m * std::cos(phase), m * std::sin(phase)};
}

}  // namespace rime::render
