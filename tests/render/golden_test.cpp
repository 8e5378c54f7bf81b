// Statistical golden-image tests (Mitsuba 3 style; docs/render/golden.md). Each case renders a
// shipped scene small and at modest spp with a seed the reference did not use, and compares it
// with tests/render/golden/NAME.exr (a rime render EXR at many spp: mean and variance per
// pixel) by a per-pixel Welch test and an image-mean test. A failure writes diff images to
// build/test-scratch/golden/NAME/.
//
// Bless (after an intended change of the images):
//   RIME_BLESS_GOLDEN=1 ./build/bin/rime_render_tests --gtest_filter='Golden.*'
// or tools/bless-golden.sh, then look at the references and commit them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "io/exr_image.h"
#include "render/golden_compare.h"
#include "render/render_output.h"
#include "render/scene_from_file.h"
#include "scene/scene.h"

namespace {

namespace fs = std::filesystem;
using namespace rime::render;

struct GoldenCase {
    const char* name;
    const char* scene;                   // relative to the source tree
    std::vector<std::string> overrides;  // size and the like, shared by test and reference
    int testSpp = 64;
    int referenceSpp = 2048;
};

std::vector<GoldenCase> goldenCases() {
    return {
        {"ice_box", "scenes/render/ice_box.toml",
         {"render.width=64", "render.height=48"}, 64, 4096},
        {"bubble_uniform", "scenes/render/bubble_uniform.toml",
         {"render.width=64", "render.height=64"}, 64, 4096},
        // The drained, swirled film in the studio map: thickness field, environment map
        // importance sampling, plastic floor.
        {"soap_bubble", "scenes/render/soap_bubble.toml",
         {"render.width=64", "render.height=48"}, 64, 4096},
        // 441 ellipsoid glyphs of a committed 21² r_g = +3/5 solve (the golden test checks the
        // renderer, not the solver).
        {"granular_glyphs", "scenes/render/granular_glyphs.toml",
         {"render.width=64", "render.height=48",
          "render.glyphs.source=\"tests/render/golden/prolate_3_5_21\"", "render.glyphs.stride=1",
          "render.glyphs.radius=0"},
         64, 4096},
    };
}

fs::path referencePath(const GoldenCase& c) {
    return fs::path(RIME_SOURCE_DIR) / "tests/render/golden" / (std::string(c.name) + ".exr");
}

struct Rendered {
    RenderImage image;
    RenderSettings settings;
    CameraDesc camera;
};

// Scenes name their assets relative to the source tree's root, as users run them.
class InSourceTree {
public:
    InSourceTree() : mPrevious(fs::current_path()) { fs::current_path(RIME_SOURCE_DIR); }
    ~InSourceTree() { fs::current_path(mPrevious); }

private:
    fs::path mPrevious;
};

Rendered renderCase(const GoldenCase& c, int spp, uint64_t seed) {
    const InSourceTree cwd;
    const auto sc = rime::scene::loadSceneOrThrow(std::string(RIME_SOURCE_DIR) + "/" + c.scene,
                                                  c.overrides);
    const SceneDesc desc = sceneDescFromScene(sc);
    RenderSettings rs = renderSettingsFromScene(sc);
    rs.spp = spp;
    rs.seed = seed;
    rs.showProgress = false;
    const RenderScene scene(desc);
    return {renderImage(scene, rs), rs, desc.camera};
}

StatisticalImage statisticalImageOf(const RenderImage& img) {
    StatisticalImage s;
    s.width = img.width;
    s.height = img.height;
    s.samples = img.beauty.sampleCount(0, 0);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const Rgb m = img.beauty.mean(x, y), v = img.beauty.varianceOfMean(x, y);
            s.mean.insert(s.mean.end(), {m.r, m.g, m.b});
            s.varianceOfMean.insert(s.varianceOfMean.end(), {v.r, v.g, v.b});
        }
    return s;
}

bool blessing() {
    const char* v = std::getenv("RIME_BLESS_GOLDEN");
    return v && *v && std::string(v) != "0";
}

constexpr uint64_t kReferenceSeed = 1000003, kTestSeed = 7;

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, MatchesReferenceStatistically) {
    const GoldenCase& c = GetParam();
    const fs::path ref = referencePath(c);
    if (blessing()) {
        const Rendered r = renderCase(c, c.referenceSpp, kReferenceSeed);
        writeRenderExr(ref.string(), r.image, r.settings, r.camera,
                       {{"rime/golden/scene", std::string(c.scene)}});
        GTEST_SKIP() << "blessed " << ref << " (" << c.referenceSpp << " spp)";
    }
    ASSERT_TRUE(fs::exists(ref)) << ref << " is missing: bless it (see this file's header)";
    const StatisticalImage reference =
        statisticalImageFromExr(rime::io::readExr(ref.string()), ref.string());
    const Rendered r = renderCase(c, c.testSpp, kTestSeed);
    const StatisticalImage test = statisticalImageOf(r.image);
    const GoldenResult result = compareStatistically(test, reference);
    if (!result.passed) {
        const fs::path dir = fs::path(RIME_BINARY_DIR) / "test-scratch/golden" / c.name;
        writeGoldenDiffImages(dir.string(), test, reference, result);
        writeRenderExr((dir / "test.exr").string(), r.image, r.settings, r.camera);
        ADD_FAILURE() << c.name << ": " << result.summary() << "; diff images in " << dir;
    }
    RecordProperty("pass_fraction", std::to_string(result.passFraction));
}

INSTANTIATE_TEST_SUITE_P(Render, Golden, ::testing::ValuesIn(goldenCases()),
                         [](const auto& info) { return std::string(info.param.name); });

// How the thresholds were chosen (docs/render/golden.md): for each case, 20 test seeds with
// no change, and the same with the image 1%, 2% and 3% brighter. Run with
//   rime_render_tests --gtest_also_run_disabled_tests --gtest_filter='*Calibrate*'
TEST(GoldenCompare, DISABLED_Calibrate) {
    for (const GoldenCase& c : goldenCases()) {
        const fs::path ref = referencePath(c);
        const StatisticalImage reference =
            statisticalImageFromExr(rime::io::readExr(ref.string()), ref.string());
        for (double gain : {1.0, 1.01, 1.02, 1.03}) {
            double minPass = 1, maxZ = 0, sumPass = 0;
            int failures = 0;
            for (uint64_t seed = 100; seed < 120; ++seed) {
                StatisticalImage test = statisticalImageOf(renderCase(c, c.testSpp, seed).image);
                for (double& m : test.mean) m *= gain;
                const GoldenResult r = compareStatistically(test, reference);
                minPass = std::min(minPass, r.passFraction);
                sumPass += r.passFraction;
                maxZ = std::max(maxZ, std::abs(r.meanTZ));
                failures += !r.passed;
            }
            std::printf("%-16s gain %.2f: pass fraction mean %.4f min %.4f, max |z| %.2f, "
                        "%d/20 fail\n",
                        c.name, gain, sumPass / 20, minPass, maxZ, failures);
        }
    }
}

// The comparison must catch what a golden test exists for: a 3% change of brightness, and a
// local change (one region darker), on an image that passes unchanged. The same render with
// another seed is the "unchanged" case.
TEST(GoldenCompare, DetectsSmallBrightnessAndLocalChanges) {
    const GoldenCase c = goldenCases().front();
    const StatisticalImage a = statisticalImageOf(renderCase(c, 256, 11).image);
    const StatisticalImage b = statisticalImageOf(renderCase(c, 64, 12).image);
    const GoldenResult same = compareStatistically(b, a);
    EXPECT_TRUE(same.passed) << same.summary();

    StatisticalImage brighter = b;
    for (double& m : brighter.mean) m *= 1.03;
    const GoldenResult bright = compareStatistically(brighter, a);
    EXPECT_FALSE(bright.passed) << bright.summary();

    StatisticalImage patch = b;
    for (int y = 10; y < 30; ++y)
        for (int x = 20; x < 44; ++x)
            for (int k = 0; k < 3; ++k) patch.mean[3 * (y * b.width + x) + k] *= 0.8;
    const GoldenResult local = compareStatistically(patch, a);
    EXPECT_FALSE(local.passed) << local.summary();
    EXPECT_GT(local.failedPixels, 100);
}

TEST(GoldenCompare, NonFiniteOrMissizedImagesFail) {
    StatisticalImage a;
    a.width = 2;
    a.height = 1;
    a.mean = {1, 1, 1, 1, 1, 1};
    a.varianceOfMean = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
    StatisticalImage b = a;
    EXPECT_TRUE(compareStatistically(b, a).passed);
    b.mean[4] = NAN;
    EXPECT_FALSE(compareStatistically(b, a).passed);
    b = a;
    b.width = 1;
    EXPECT_THROW(compareStatistically(b, a), rime::InputError);
}

}  // namespace
