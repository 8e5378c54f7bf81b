#include "surface/transfer.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/warp.h"
#include "surface/kernel.h"
#include "linalg/small_linalg.h"

namespace rime::surface {

using linalg::orthonormalBasis;

using core::Vec3d;
using core::Vec3f;

void transferWeightSums(core::Device d, core::Span<const Vec3f> lPositions,
                        core::Span<const Vec3f> ePositions, const Neighborhood& lToE,
                        core::Span<float> sums) {
    if (lToE.targetCount() != lPositions.size() || sums.size() != lPositions.size())
        throw Error("transferWeightSums: sizes do not match");
    const NeighborView nb = lToE.view();
    const float h = lToE.radius;
    const Vec3f* xl = lPositions.data();
    const Vec3f* xe = ePositions.data();
    float* s = sums.data();
    core::GroupRows(
        d, lPositions.size(), kLRowLanes, RIME_XPU_LAMBDA(int64_t p, int lane, int lanes) {
            float sum = 0.0f;
            RIME_UNROLL(4)
            for (uint64_t k = nb.begin(p) + static_cast<uint64_t>(lane); k < nb.end(p);
                 k += static_cast<uint64_t>(lanes))
                sum += QuinticKernel::w3(length(xl[p] - xe[nb.indices[k]]), h);
            sum = core::WarpSum(sum, lanes);
            if (lane == 0) s[p] = sum;
        });
}

namespace {

// Scale and round per element type (nvcc refuses if-constexpr on
// captured variables inside extended lambdas).
RIME_XPU_INLINE double scaled(double f, float a) { return f * a; }
RIME_XPU_INLINE Vec3d scaled(double f, const Vec3f& a) { return {f * a.x, f * a.y, f * a.z}; }
RIME_XPU_INLINE float rounded(double a) { return static_cast<float>(a); }
RIME_XPU_INLINE Vec3f rounded(const Vec3d& a) {
    return {static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z)};
}

template <typename T, typename Acc>
void splat(core::Device d, core::Span<const Vec3f> ePositions, core::Span<const Vec3f> lPositions,
           const Neighborhood& eToL, core::Span<const float> weightSums, core::Span<const T> amount,
           core::Span<T> out) {
    if (eToL.targetCount() != ePositions.size() || out.size() != ePositions.size() ||
        amount.size() != lPositions.size() || weightSums.size() != lPositions.size())
        throw Error("splatConservative: sizes do not match");
    const NeighborView nb = eToL.view();
    const float h = eToL.radius;
    const Vec3f* xl = lPositions.data();
    const Vec3f* xe = ePositions.data();
    const float* S = weightSums.data();
    const T* a = amount.data();
    T* o = out.data();
    core::RowFold(
        d, ePositions.size(), nb.offsets, Acc{},
        RIME_XPU_LAMBDA(int64_t e, uint64_t k) {
            const uint32_t p = nb.indices[k];
            // The same float expression as in transferWeightSums, so the
            // weights of one L particle sum to exactly S_p's terms.
            const float w = QuinticKernel::w3(length(xl[p] - xe[e]), h);
            return w == 0.0f ? Acc{} : scaled(static_cast<double>(w) / S[p], a[p]);
        },
        RIME_XPU_LAMBDA(const Acc& x, const Acc& y) { return x + y; },
        RIME_XPU_LAMBDA(int64_t e, const Acc& total) { o[e] = rounded(total); });
}

// Shepard's sums: sum of w, sum of w q.
struct WeightedSums {
    double weight = 0.0, sum[kMaxShepardFields] = {};
};

}  // namespace

void splatConservative(core::Device d, core::Span<const Vec3f> ePositions,
                       core::Span<const Vec3f> lPositions, const Neighborhood& eToL,
                       core::Span<const float> weightSums, core::Span<const float> amount,
                       core::Span<float> out) {
    splat<float, double>(d, ePositions, lPositions, eToL, weightSums, amount, out);
}

void splatConservative(core::Device d, core::Span<const Vec3f> ePositions,
                       core::Span<const Vec3f> lPositions, const Neighborhood& eToL,
                       core::Span<const float> weightSums, core::Span<const Vec3f> amount,
                       core::Span<Vec3f> out) {
    splat<Vec3f, Vec3d>(d, ePositions, lPositions, eToL, weightSums, amount, out);
}

void interpolateShepard(core::Device d, core::Span<const Vec3f> ePositions,
                        core::Span<const Vec3f> lPositions, const Neighborhood& eToL,
                        const ShepardField* fields, int count) {
    if (count < 1 || count > kMaxShepardFields) throw Error("interpolateShepard: 1 to 3 fields");
    if (eToL.targetCount() != ePositions.size())
        throw Error("interpolateShepard: sizes do not match");
    const float* q[kMaxShepardFields] = {};
    float* o[kMaxShepardFields] = {};
    float fallback[kMaxShepardFields] = {};
    for (int f = 0; f < count; ++f) {
        if (fields[f].q.size() != lPositions.size() || fields[f].out.size() != ePositions.size())
            throw Error("interpolateShepard: sizes do not match");
        q[f] = fields[f].q.data();
        o[f] = fields[f].out.data();
        fallback[f] = fields[f].fallback;
    }
    const NeighborView nb = eToL.view();
    const float h = eToL.radius;
    const Vec3f* xl = lPositions.data();
    const Vec3f* xe = ePositions.data();
    const float* q0 = q[0];
    const float* q1 = q[1];
    const float* q2 = q[2];
    float* o0 = o[0];
    float* o1 = o[1];
    float* o2 = o[2];
    const float f0 = fallback[0], f1 = fallback[1], f2 = fallback[2];
    core::RowFold(
        d, ePositions.size(), nb.offsets, WeightedSums{},
        RIME_XPU_LAMBDA(int64_t e, uint64_t k) {
            const uint32_t p = nb.indices[k];
            const double w = QuinticKernel::w3(length(xl[p] - xe[e]), h);
            WeightedSums t;
            t.weight = w;
            t.sum[0] = w * q0[p];
            if (q1) t.sum[1] = w * q1[p];
            if (q2) t.sum[2] = w * q2[p];
            return t;
        },
        RIME_XPU_LAMBDA(const WeightedSums& x, const WeightedSums& y) {
            WeightedSums t;
            t.weight = x.weight + y.weight;
            for (int f = 0; f < kMaxShepardFields; ++f) t.sum[f] = x.sum[f] + y.sum[f];
            return t;
        },
        RIME_XPU_LAMBDA(int64_t e, const WeightedSums& t) {
            const bool any = t.weight > 0.0;
            o0[e] = any ? static_cast<float>(t.sum[0] / t.weight) : f0;
            if (o1) o1[e] = any ? static_cast<float>(t.sum[1] / t.weight) : f1;
            if (o2) o2[e] = any ? static_cast<float>(t.sum[2] / t.weight) : f2;
        });
}

void interpolateShepard(core::Device d, core::Span<const Vec3f> ePositions,
                        core::Span<const Vec3f> lPositions, const Neighborhood& eToL,
                        core::Span<const float> q, float fallback, core::Span<float> out) {
    const ShepardField field{q, fallback, out};
    interpolateShepard(d, ePositions, lPositions, eToL, &field, 1);
}

namespace {

// gatherApic's weighted moments of one L point (summed over a row's lanes by core::WarpSum).
struct GatherMoments {
    double sw = 0.0, su = 0.0, ss = 0.0, suu = 0.0, sus = 0.0, sss = 0.0;
    Vec3d sv{}, svu{}, svs{};
    RIME_XPU_INLINE GatherMoments operator+(const GatherMoments& o) const {
        GatherMoments r;
        r.sw = sw + o.sw;
        r.su = su + o.su;
        r.ss = ss + o.ss;
        r.suu = suu + o.suu;
        r.sus = sus + o.sus;
        r.sss = sss + o.sss;
        r.sv = sv + o.sv;
        r.svu = svu + o.svu;
        r.svs = svs + o.svs;
        return r;
    }
};

}  // namespace

void gatherApic(core::Device d, const ParticleSet& e, ParticleSet& l, const Neighborhood& lToE,
                const OpenEdge* edge) {
    const OpenEdge mirror = edge ? *edge : OpenEdge{};
    if (lToE.targetCount() != l.size()) throw Error("gatherApic: neighbourhood is not L's");
    const NeighborView nb = lToE.view();
    const float h = lToE.radius;
    const Vec3f* xe = e.data<Attr::Position>();
    const Vec3f* ve = e.data<Attr::Velocity>();
    const Vec3f* xl = l.data<Attr::Position>();
    const Vec3f* nl = l.data<Attr::Normal>();
    Vec3f* vl = l.data<Attr::Velocity>();
    Vec3f* cx = l.data<Attr::AffineX>();
    Vec3f* cy = l.data<Attr::AffineY>();
    Vec3f* cz = l.data<Attr::AffineZ>();
    core::GroupRows(
        d, l.size(), kLRowLanes, RIME_XPU_LAMBDA(int64_t p, int lane, int lanes) {
            Vec3f t1, t2;
            orthonormalBasis(nl[p], &t1, &t2);
            // Weighted moments in p's tangent frame (u, s in units of h); lane `lane` of `lanes`
            // takes every lanes-th neighbour (core::GroupRows), core::WarpSum adds the lanes.
            GatherMoments m;
            const double ih = 1.0 / h;
            RIME_UNROLL(4)
            for (uint64_t k = nb.begin(p) + static_cast<uint64_t>(lane); k < nb.end(p);
                 k += static_cast<uint64_t>(lanes)) {
                const uint32_t j = nb.indices[k];
                auto add = [&](const Vec3f& xj, const Vec3d& vj) {
                    const Vec3f dx = xj - xl[p];
                    const double w = QuinticKernel::w3(length(dx), h);
                    if (w <= 0.0) return;
                    const double u = dot(dx, t1) * ih, s = dot(dx, t2) * ih;
                    m.sw += w;
                    m.su += w * u;
                    m.ss += w * s;
                    m.suu += w * u * u;
                    m.sus += w * u * s;
                    m.sss += w * s * s;
                    m.sv += vj * w;
                    m.svu += vj * (w * u);
                    m.svs += vj * (w * s);
                };
                const Vec3d vj{ve[j].x, ve[j].y, ve[j].z};
                add(xe[j], vj);
                Vec3f g;
                if (mirror.mirror(xe[j], h, &g)) add(g, vj * -1.0);
            }
            m = core::WarpSum(m, lanes);
            if (lane != 0) return;
            const double sw = m.sw;
            if (!(sw > 0.0)) {
                vl[p] = cx[p] = cy[p] = cz[p] = Vec3f{};
                return;
            }
            // Weighted linear fit v(x) = v_p + G (x - x_p), G tangential, about
            // the weighted centroid: B and D centred, G = B D^-1. Centring makes
            // the gather exact for affine fields on irregular E neighbourhoods,
            // where sum w (x_e - x_p) != 0 (APIC's B-spline identity does not hold).
            const double ub = m.su / sw, sb = m.ss / sw;
            const Vec3d vb = m.sv / sw;
            const double D00 = m.suu / sw - ub * ub, D01 = m.sus / sw - ub * sb,
                         D11 = m.sss / sw - sb * sb;
            const Vec3d B0 = m.svu / sw - vb * ub, B1 = m.svs / sw - vb * sb;
            const double det = D00 * D11 - D01 * D01;
            Vec3d g0{}, g1{};  // per unit of h
            if (det > 1e-8 * (D00 + D11) * (D00 + D11)) {
                const double i00 = D11 / det, i01 = -D01 / det, i11 = D00 / det;
                g0 = B0 * i00 + B1 * i01;
                g1 = B0 * i01 + B1 * i11;
            }
            const Vec3d v = vb - g0 * ub - g1 * sb;
            g0 = g0 * ih;
            g1 = g1 * ih;
            vl[p] = {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
            // C = g0 t1^T + g1 t2^T, stored by rows.
            const Vec3d T1{t1.x, t1.y, t1.z}, T2{t2.x, t2.y, t2.z};
            auto row = [&](double a0, double a1) {
                return Vec3f{static_cast<float>(a0 * T1.x + a1 * T2.x),
                             static_cast<float>(a0 * T1.y + a1 * T2.y),
                             static_cast<float>(a0 * T1.z + a1 * T2.z)};
            };
            cx[p] = row(g0.x, g1.x);
            cy[p] = row(g0.y, g1.y);
            cz[p] = row(g0.z, g1.z);
        });
}

}  // namespace rime::surface
