#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <variant>

#include "io/exr_image.h"
#include "render/render_output.h"
#include "render_test_scenes.h"

namespace {
using namespace rime::render;

TEST(RenderOutput, ExrHasEveryLayerAndTheHeader) {
    const SceneDesc desc = rime::render::testing::mixedScene();
    const RenderScene scene(desc);
    RenderSettings rs;
    rs.width = 12;
    rs.height = 9;
    rs.spp = 4;
    rs.seed = 99;
    rs.showProgress = false;
    const RenderImage img = renderImage(scene, rs);
    const auto dir = std::filesystem::temp_directory_path() / "rime_render_output_test";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "frame.0001.exr").string();
    writeRenderExr(path, img, rs, desc.camera,
                   {{"rime/frame", int64_t{1}}, {"rime/spp", std::string("not this")}});
    ASSERT_TRUE(rime::io::isCompleteExr(path));
    const rime::io::ExrImage back = rime::io::readExr(path);
    EXPECT_EQ(back.width, 12);
    EXPECT_EQ(back.height, 9);
    for (const char* name : {"R", "G", "B", "A", "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y",
                             "N.Z", "Z", "variance.R", "variance.G", "variance.B"})
        EXPECT_NE(back.find(name), nullptr) << name;
    EXPECT_EQ(back.channels.size(), 14u);
    // Values survive as float: beauty mean and per-sample variance of one pixel.
    const Rgb m = img.beauty.mean(5, 4), v = img.beauty.variance(5, 4);
    EXPECT_EQ(back.find("G")->values[4 * 12 + 5], static_cast<float>(m.g));
    EXPECT_EQ(back.find("variance.B")->values[4 * 12 + 5], static_cast<float>(v.b));
    auto meta = [&](const char* key) { return back.metadata.at(key); };
    EXPECT_EQ(std::get<int32_t>(meta("rime/spp")), 4);  // ...but never replace ours
    EXPECT_EQ(std::get<int32_t>(meta("rime/seed")), 99);  // int64 that fits: an int attribute
    EXPECT_EQ(std::get<std::string>(meta("rime/camera/position")), "0 -4 1.5");
    EXPECT_DOUBLE_EQ(std::get<double>(meta("rime/camera/fov")), 45);
    EXPECT_GT(std::get<double>(meta("rime/renderTime")), 0);
    EXPECT_TRUE(back.metadata.count("rime/version"));
    EXPECT_EQ(std::get<int32_t>(meta("rime/frame")), 1);  // extra keys are added...
    std::filesystem::remove_all(dir);
}

}  // namespace
