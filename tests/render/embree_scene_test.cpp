#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "render/embree_scene.h"

namespace {
using rime::render::EmbreeScene;
using rime::render::RayHit;
using rime::render::Vec3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(EmbreeScene, TriangleHitDistanceNormalAndBarycentrics) {
    EmbreeScene scene;
    const uint32_t id = scene.addTriangleMesh({{0, 0, 2}, {1, 0, 2}, {0, 1, 2}}, {0, 1, 2});
    scene.commit();
    RayHit hit;
    ASSERT_TRUE(scene.intersect({0.25, 0.5, 0}, {0, 0, 1}, 0, kInf, hit));
    EXPECT_EQ(hit.geometry, id);
    EXPECT_EQ(hit.primitive, 0u);
    EXPECT_NEAR(hit.t, 2.0, 1e-6);
    EXPECT_NEAR(hit.u, 0.25, 1e-6);  // weight of vertex 1
    EXPECT_NEAR(hit.v, 0.5, 1e-6);   // weight of vertex 2
    // Ng = (v1 - v0) x (v2 - v0) = +z for this counter-clockwise triangle.
    EXPECT_GT(hit.ng.z, 0);
    EXPECT_FALSE(scene.intersect({2, 2, 0}, {0, 0, 1}, 0, kInf, hit));
    EXPECT_FALSE(scene.intersect({0.25, 0.5, 0}, {0, 0, 1}, 0, 1.5, hit));
    EXPECT_TRUE(scene.occluded({0.25, 0.5, 0}, {0, 0, 1}, 0, 3));
    EXPECT_FALSE(scene.occluded({0.25, 0.5, 0}, {0, 0, 1}, 0, 1.9));
}

TEST(EmbreeScene, SphereHitFromOutsideAndInside) {
    EmbreeScene scene;
    scene.addTriangleMesh({{0, 0, 50}, {1, 0, 50}, {0, 1, 50}}, {0, 1, 2});
    const uint32_t id = scene.addSpheres({{0, 0, 0}, {10, 0, 0}}, {1.0, 0.5});
    scene.commit();
    RayHit hit;
    ASSERT_TRUE(scene.intersect({10, 0, -5}, {0, 0, 1}, 0, kInf, hit));
    EXPECT_EQ(hit.geometry, id);
    EXPECT_EQ(hit.primitive, 1u);
    EXPECT_NEAR(hit.t, 4.5, 1e-5);
    // From the centre the ray must find the far wall (exit root), distance = radius.
    ASSERT_TRUE(scene.intersect({0, 0, 0}, {0.6, 0.8, 0}, 0, kInf, hit));
    EXPECT_EQ(hit.primitive, 0u);
    EXPECT_NEAR(hit.t, 1.0, 1e-5);
    EXPECT_GT(hit.ng.x * 0.6 + hit.ng.y * 0.8, 0);  // outward normal
}

TEST(EmbreeScene, InvalidInputAndEmbreeErrorsThrow) {
    EXPECT_THROW(EmbreeScene("threads=abc"), rime::Error);  // Embree rejects the config
    EmbreeScene scene;
    EXPECT_THROW(scene.addTriangleMesh({{0, 0, 0}}, {0, 1, 2}), rime::InputError);
    EXPECT_THROW(scene.addSpheres({{0, 0, 0}}, {-1.0}), rime::InputError);
    RayHit hit;
    EXPECT_THROW(scene.intersect({0, 0, 0}, {0, 0, 1}, 0, 1, hit), rime::Error);
}

}  // namespace
