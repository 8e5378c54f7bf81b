#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/interrupt.h"
#include "render/renderer.h"
#include "render_test_scenes.h"

namespace {
using namespace rime::render;
using rime::render::testing::mixedScene;

RenderSettings smallSettings() {
    RenderSettings rs;
    rs.width = 37;  // not a multiple of the tile size: partial tiles too
    rs.height = 23;
    rs.spp = 8;
    rs.maxDepth = 6;
    rs.seed = 1234;
    rs.tileSize = 8;
    rs.showProgress = false;
    return rs;
}

// The BVH is built under the same thread limit as the render, so a build that depended on
// the thread count would show here too (Embree #20).
RenderImage renderWithThreads(int threads, const RenderSettings& rs) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const RenderScene scene(mixedScene());
    return renderImage(scene, rs);
}

bool bitIdentical(const RenderImage& a, const RenderImage& b) {
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const Rgb ma = a.beauty.mean(x, y), mb = b.beauty.mean(x, y);
            const Rgb va = a.beauty.variance(x, y), vb = b.beauty.variance(x, y);
            if (std::memcmp(&ma, &mb, sizeof ma) != 0 || std::memcmp(&va, &vb, sizeof va) != 0)
                return false;
        }
    auto same = [](const std::vector<float>& p, const std::vector<float>& q) {
        return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * 4) == 0;
    };
    return same(a.alpha, b.alpha) && same(a.albedo, b.albedo) && same(a.normal, b.normal) &&
           same(a.depth, b.depth);
}

TEST(Renderer, SameSeedIsBitIdenticalWithOneAndTwoThreads) {
    const RenderSettings rs = smallSettings();
    const RenderImage one = renderWithThreads(1, rs);
    const RenderImage two = renderWithThreads(2, rs);
    EXPECT_TRUE(bitIdentical(one, two));
    EXPECT_EQ(one.stats.rays, two.stats.rays);
}

// The command line's --threads goes through RenderSettings::threads (a task arena).
TEST(Renderer, ThreadSettingDoesNotChangeTheImage) {
    RenderSettings rs = smallSettings();
    const RenderScene scene(mixedScene());
    rs.threads = 1;
    const RenderImage one = renderImage(scene, rs);
    rs.threads = 2;
    const RenderImage two = renderImage(scene, rs);
    rs.threads = 3;
    rs.tileSize = 5;  // tiling changes who renders a pixel, never what it gets
    const RenderImage three = renderImage(scene, rs);
    EXPECT_TRUE(bitIdentical(one, two));
    EXPECT_TRUE(bitIdentical(one, three));
}

TEST(Renderer, DifferentSeedGivesDifferentNoise) {
    RenderSettings rs = smallSettings();
    const RenderImage a = renderWithThreads(2, rs);
    rs.seed = 1235;
    const RenderImage b = renderWithThreads(2, rs);
    EXPECT_FALSE(bitIdentical(a, b));
}

TEST(Renderer, AovsDescribeTheFirstHit) {
    RenderSettings rs = smallSettings();
    const RenderScene scene(mixedScene());
    const RenderImage img = renderImage(scene, rs);
    // The centre pixel looks at the ice sphere: alpha 1, white albedo, normal towards the
    // camera, depth a little under the 4 m to the sphere's centre minus its radius.
    const std::size_t c = static_cast<std::size_t>(rs.height / 2) * rs.width + rs.width / 2;
    EXPECT_FLOAT_EQ(img.alpha[c], 1.0f);
    EXPECT_FLOAT_EQ(img.albedo[3 * c], 1.0f);
    EXPECT_LT(img.normal[3 * c + 1], -0.5f);
    const double toCentre = std::sqrt(16 + 0.81);
    EXPECT_NEAR(img.depth[c], toCentre - 0.6, 0.1);
    // The bottom-left corner sees only the floor: full alpha and the floor's +z normal.
    const std::size_t bl = static_cast<std::size_t>(rs.height - 1) * rs.width;
    EXPECT_FLOAT_EQ(img.alpha[bl], 1.0f);
    EXPECT_NEAR(img.normal[3 * bl + 2], 1.0f, 1e-6f);
    EXPECT_GT(img.stats.rays, img.stats.paths);
}

class AlwaysInterrupted : public rime::core::Interrupter {
public:
    bool wasInterrupted() const override { return true; }
};

TEST(Renderer, InterrupterCancels) {
    RenderSettings rs = smallSettings();
    AlwaysInterrupted stop;
    rs.interrupter = &stop;
    const RenderScene scene(mixedScene());
    EXPECT_THROW(renderImage(scene, rs), rime::Cancelled);
}

TEST(Renderer, RejectsBadSettingsAndScenes) {
    const RenderScene scene(mixedScene());
    RenderSettings rs = smallSettings();
    rs.spp = 0;
    EXPECT_THROW(renderImage(scene, rs), rime::InputError);
    rs = smallSettings();
    rs.maxDepth = -1;
    EXPECT_THROW(renderImage(scene, rs), rime::InputError);
    SceneDesc bad = mixedScene();
    bad.spheres[0].material = 9;
    EXPECT_THROW(RenderScene{bad}, rime::InputError);
    bad = mixedScene();
    bad.materials[0].albedo = Spectrum(1.5);
    EXPECT_THROW(RenderScene{bad}, rime::InputError);
    bad = mixedScene();
    bad.camera.lookAt = bad.camera.position;
    const RenderScene badCamera(bad);
    EXPECT_THROW(renderImage(badCamera, smallSettings()), rime::InputError);
}

}  // namespace
