// Normals, frames, mean curvature and areas from the local fits, on a
// sphere (H = 1/R) and on an ellipsoid (analytic normal and H), on the E
// set's MELP-like resolution (about 1200 points, h = 4 dx_E) and finer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "film_test_util.h"
#include "support/devices.h"

namespace {

using rime::core::Device;
using rime::core::Vec3d;
using rime::core::Vec3f;
using namespace rime::film;
using rime::film::testing::L2;
using rime::film::testing::SurfaceFixture;

constexpr float kR = 0.05f;

struct GeometryErrors {
    double normalRms;    // rad
    double curvature;    // relative L2
    double frameOrtho;   // max |t.n|
    double areaTotal;    // |sum area / exact area - 1|
};

GeometryErrors sphereGeometry(Device d, int64_t n) {
    SurfaceFixture s(SetKind::E, d);
    sampleFibonacciSphere(s.set, n, kR);
    // Orientation hints only: perturb the sampler's normals so the fitted
    // normals cannot come from them.
    auto N = s.set.buffer<Attr::Normal>().toHost();
    for (size_t i = 0; i < N.size(); ++i) N[i] = normalize(N[i] + Vec3f{0.3f, -0.2f, 0.25f});
    s.set.buffer<Attr::Normal>().copyFromHost(N);
    s.finish(4.0f * rime::film::testing::sphereSpacing(n, kR));
    const auto P = s.set.buffer<Attr::Position>().toHost();
    const auto Nf = s.set.buffer<Attr::Normal>().toHost();
    const auto T = s.set.buffer<Attr::Tangent>().toHost();
    const auto H = s.set.buffer<Attr::MeanCurvature>().toHost();
    const auto A = s.set.buffer<Attr::Area>().toHost();
    L2 eh, en;
    double ortho = 0.0, area = 0.0;
    for (size_t i = 0; i < P.size(); ++i) {
        const Vec3f exact = P[i] / kR;
        en.add(1.0, std::acos(std::fmin(1.0, dot(Nf[i], exact) / length(exact))), 1.0);
        eh.add(1.0, H[i] - 1.0 / kR, 1.0 / kR);
        ortho = std::fmax(ortho, std::fabs(dot(T[i], Nf[i])) + std::fabs(length(T[i]) - 1.0f));
        area += A[i];
    }
    return {en.rms(), eh.relative(), ortho, std::fabs(area / (4.0 * M_PI * kR * kR) - 1.0)};
}

class FilmGeometryTest : public ::testing::TestWithParam<Device> {};

TEST_P(FilmGeometryTest, SphereNormalsCurvatureAreas) {
    RIME_REQUIRE_DEVICE(GetParam());
    const GeometryErrors coarse = sphereGeometry(GetParam(), 1200);
    const GeometryErrors fine = sphereGeometry(GetParam(), 20000);
    for (const auto& [n, e] : {std::pair{1200, coarse}, std::pair{20000, fine}})
        std::printf("  sphere n=%d: normal %.2e rad  H %.2e  frame %.1e  area %.2e\n", n, e.normalRms,
                    e.curvature, e.frameOrtho, e.areaTotal);
    // The quadratic fit's bias on a cap of radius h is O(h^2/R^2): 1.6% at
    // MELP's E resolution (h = 0.41 R), second order under refinement.
    EXPECT_LE(coarse.curvature, 0.02);
    EXPECT_LE(fine.curvature, 0.002);
    EXPECT_GT(std::log2(coarse.curvature / fine.curvature) / std::log2(std::sqrt(20000.0 / 1200.0)), 1.5);
    for (const GeometryErrors& e : {coarse, fine}) {
        EXPECT_LE(e.normalRms, 1e-3);
        EXPECT_LE(e.frameOrtho, 1e-5);
        EXPECT_LE(e.areaTotal, 0.01);
    }
}

TEST_P(FilmGeometryTest, EllipsoidNormalsAndCurvature) {
    RIME_REQUIRE_DEVICE(GetParam());
    const Vec3f semi{1.4f * kR, 1.0f * kR, 0.8f * kR};
    for (int64_t n : {5000, 20000}) {
        SurfaceFixture s(SetKind::E, GetParam());
        sampleFibonacciEllipsoid(s.set, n, semi);
        // Area of this ellipsoid ~ 4 pi (mean of products)^(1/2)... spacing from
        // the sphere of equal area (Knud Thomsen's formula, 1% accurate).
        const double p = 1.6075, ap = std::pow(semi.x * semi.y, p), bp = std::pow(semi.x * semi.z, p),
                     cp = std::pow(semi.y * semi.z, p);
        const double area = 4.0 * M_PI * std::pow((ap + bp + cp) / 3.0, 1.0 / p);
        s.finish(4.0f * static_cast<float>(std::sqrt(area / n)));
        const auto P = s.set.buffer<Attr::Position>().toHost();
        const auto N = s.set.buffer<Attr::Normal>().toHost();
        const auto H = s.set.buffer<Attr::MeanCurvature>().toHost();
        L2 en, eh;
        for (size_t i = 0; i < P.size(); ++i) {
            Vec3d g{P[i].x / (double(semi.x) * semi.x), P[i].y / (double(semi.y) * semi.y),
                    P[i].z / (double(semi.z) * semi.z)};
            g = g / std::sqrt(dot(g, g));
            const double c = N[i].x * g.x + N[i].y * g.y + N[i].z * g.z;
            en.add(1.0, std::acos(std::fmin(1.0, c)), 1.0);
            const double exact = ellipsoidMeanCurvature({P[i].x, P[i].y, P[i].z},
                                                        {semi.x, semi.y, semi.z});
            eh.add(1.0, H[i] - exact, exact);
        }
        std::printf("  ellipsoid n=%lld: normal %.2e rad  H %.2e\n", static_cast<long long>(n), en.rms(),
                    eh.relative());
        EXPECT_LE(en.rms(), 5e-3);
        EXPECT_LE(eh.relative(), 0.02);
    }
}

RIME_INSTANTIATE_DEVICES(FilmGeometryTest);

// The analytic formula itself, at the poles and equator of (a, b, c):
// H = (c/a^2 + c/b^2)/2 at (0, 0, c), etc.
TEST(EllipsoidCurvature, MatchesPrincipalCurvaturesAtAxes) {
    const Vec3d s{3.0, 2.0, 1.5};
    EXPECT_NEAR(ellipsoidMeanCurvature({0, 0, s.z}, s), 0.5 * (s.z / (s.x * s.x) + s.z / (s.y * s.y)), 1e-12);
    EXPECT_NEAR(ellipsoidMeanCurvature({s.x, 0, 0}, s), 0.5 * (s.x / (s.y * s.y) + s.x / (s.z * s.z)), 1e-12);
    EXPECT_NEAR(ellipsoidMeanCurvature({0, 2.0, 0}, {2, 2, 2}), 0.5, 1e-12);
}

}  // namespace
