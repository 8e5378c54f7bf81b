// Points to density / velocity grids: conservation, centring, mass-weighted
// velocity, determinism across thread counts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "core/parallel.h"
#include "io/rasterize.h"

namespace rime::io {
namespace {

using core::Vec3f;

PointCache cloud(size_t n, bool withPscale, uint64_t seed = 3) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> g(0.0f, 0.2f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    PointCache pc;
    for (size_t i = 0; i < n; ++i) pc.P.push_back({g(rng), g(rng) + 1.0f, g(rng) - 0.3f});
    if (withPscale) {
        auto& r = pc.set<float>("pscale");
        for (float& x : r) x = 0.002f + 0.05f * u(rng);  // from under a voxel to several
    }
    auto& v = pc.set<Vec3f>("v");
    for (size_t i = 0; i < n; ++i) v[i] = {u(rng), -u(rng), 2.0f * u(rng) - 1.0f};
    return pc;
}

double integral(const FloatGrid& d) {
    double sum = 0;
    for (float x : d.values) sum += x;
    return sum * d.voxelSize * d.voxelSize * d.voxelSize;
}

TEST(Rasterize, DensityIntegratesToPointCount) {
    for (const bool withPscale : {false, true}) {
        const PointCache pc = cloud(20000, withPscale);
        RasterizeSettings s;
        s.voxelSize = 0.02;
        const RasterizedPoints r = rasterizePoints(pc, s);
        EXPECT_EQ(r.density.name, "density");
        EXPECT_EQ(r.density.gridClass, GridClass::FogVolume);
        EXPECT_NEAR(integral(r.density), 20000.0, 20000.0 * 1e-5) << "pscale " << withPscale;
        for (float x : r.density.values) ASSERT_GE(x, 0.0f);
    }
}

TEST(Rasterize, SinglePointIsCentred) {
    // With the one-voxel kernel a quadratic B-spline reproduces linear
    // functions: the density's centroid is the point itself.
    PointCache pc;
    pc.P = {{0.1234f, -0.0567f, 0.0101f}};
    RasterizeSettings s;
    s.voxelSize = 0.05;
    const FloatGrid d = rasterizePoints(pc, s).density;
    EXPECT_EQ(d.dims, (core::Vec3i{3, 3, 3}));  // support of 3 voxels per axis
    double sum = 0, cx = 0, cy = 0, cz = 0;
    for (int k = d.boxMin.z; k < d.boxMin.z + d.dims.z; ++k)
        for (int j = d.boxMin.y; j < d.boxMin.y + d.dims.y; ++j)
            for (int i = d.boxMin.x; i < d.boxMin.x + d.dims.x; ++i) {
                const double w = d.at(i, j, k);
                const core::Vec3d c = d.voxelCentre(i, j, k);
                sum += w;
                cx += w * c.x;
                cy += w * c.y;
                cz += w * c.z;
            }
    EXPECT_NEAR(sum * 0.05 * 0.05 * 0.05, 1.0, 1e-6);
    EXPECT_NEAR(cx / sum, 0.1234, 1e-6);
    EXPECT_NEAR(cy / sum, -0.0567, 1e-6);
    EXPECT_NEAR(cz / sum, 0.0101, 1e-6);

    // A larger radius spreads the same single point over more voxels.
    pc.set<float>("pscale", {0.5f});
    const FloatGrid wide = rasterizePoints(pc, s).density;
    EXPECT_GT(wide.dims.x, 20);
    EXPECT_NEAR(integral(wide), 1.0, 1e-5);
}

TEST(Rasterize, VelocityIsMassWeighted) {
    // Two points on the same voxel centre: v = (m1 v1 + m2 v2) / (m1 + m2).
    PointCache pc;
    pc.P = {{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
    pc.set<Vec3f>("v", {{1, 0, 0}, {0, 2, 0}});
    pc.set<float>("mass", {3.0f, 1.0f});
    RasterizeSettings s;
    s.voxelSize = 0.1;
    const RasterizedPoints r = rasterizePoints(pc, s);
    ASSERT_TRUE(r.velocity.has_value());
    EXPECT_EQ(r.velocity->vectorType, VectorType::ContravariantRelative);
    EXPECT_EQ(r.velocity->name, "v");
    const Vec3f c = r.velocity->sample(0, 0, 0);
    EXPECT_NEAR(c.x, 0.75f, 1e-6f);
    EXPECT_NEAR(c.y, 0.5f, 1e-6f);
    EXPECT_NEAR(c.z, 0.0f, 1e-6f);
    // Uniform velocity is reproduced wherever a point reaches.
    PointCache u = cloud(5000, true);
    for (Vec3f& v : u.get<Vec3f>("v")) v = {0.5f, -1.0f, 2.0f};
    const RasterizedPoints ru = rasterizePoints(u, s);
    for (size_t i = 0; i < ru.velocity->values.size(); ++i) {
        if (ru.density.values[i] == 0.0f) continue;
        ASSERT_NEAR(ru.velocity->values[i].x, 0.5f, 1e-5f);
        ASSERT_NEAR(ru.velocity->values[i].y, -1.0f, 1e-5f);
        ASSERT_NEAR(ru.velocity->values[i].z, 2.0f, 1e-5f);
    }
}

TEST(Rasterize, SameResultForAnyThreadCount) {
    const PointCache pc = cloud(30000, true, 11);
    RasterizeSettings s;
    s.voxelSize = 0.015;
    const int saved = core::threadCount();
    core::setThreadCount(1);
    const RasterizedPoints a = rasterizePoints(pc, s);
    core::setThreadCount(4);
    const RasterizedPoints b = rasterizePoints(pc, s);
    core::setThreadCount(saved);
    EXPECT_TRUE(a.density.values == b.density.values);
    EXPECT_TRUE(a.velocity->values == b.velocity->values);
}

TEST(Rasterize, InvalidInput) {
    PointCache pc = cloud(10, false);
    RasterizeSettings s;
    EXPECT_THROW(rasterizePoints(pc, s), InputError);  // no voxel size
    s.voxelSize = 1e-6;
    EXPECT_THROW(rasterizePoints(pc, s), InputError);  // too many voxels
    s.voxelSize = 0.1;
    pc.set<int32_t>("pscale");
    EXPECT_THROW(rasterizePoints(pc, s), InputError);  // pscale of the wrong type
    PointCache none;
    const RasterizedPoints r = rasterizePoints(none, s);
    EXPECT_EQ(r.density.voxelCount(), 0u);
    EXPECT_FALSE(r.velocity.has_value());
}

}  // namespace
}  // namespace rime::io
