#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "io/png_image.h"

namespace fs = std::filesystem;

namespace {

TEST(Png, SrgbCurve) {
    EXPECT_FLOAT_EQ(rime::io::linearToSrgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(rime::io::linearToSrgb(1.0f), 1.0f);
    EXPECT_NEAR(rime::io::linearToSrgb(0.18f), 0.4614f, 1e-4f);  // mid grey
    EXPECT_NEAR(rime::io::linearToSrgb(0.002f), 12.92f * 0.002f, 1e-7f);
    EXPECT_EQ(rime::io::linearToSrgb(-0.3f), 0.0f);  // out of gamut clamps
    EXPECT_EQ(rime::io::linearToSrgb(7.0f), 1.0f);
    EXPECT_EQ(rime::io::linearToSrgb(NAN), 0.0f);
}

TEST(Png, RoundTripAndExternalDecoder) {
    const fs::path d = fs::path(RIME_BINARY_DIR) / "test-scratch" / "png";
    fs::remove_all(d);
    fs::create_directories(d);
    const int w = 31, h = 17;
    std::vector<uint8_t> px(static_cast<size_t>(w * h * 4));
    for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint8_t>((i * 37) ^ (i >> 3));
    const std::string path = (d / "a.png").string();
    rime::io::writePng(path, w, h, 4, px);
    int rw = 0, rh = 0, rc = 0;
    EXPECT_EQ(rime::io::readPng(path, rw, rh, rc), px);
    EXPECT_EQ(rw, w);
    EXPECT_EQ(rh, h);
    EXPECT_EQ(rc, 4);
    // An independent decoder accepts the file (Python's zlib + our layout is
    // not independent, so use ImageMagick when present).
    if (fs::exists("/usr/bin/identify")) {
        const std::string cmd = "/usr/bin/identify '" + path + "' > /dev/null 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0);
    }
}

TEST(Png, PreviewEncodesAndClamps) {
    const fs::path d = fs::path(RIME_BINARY_DIR) / "test-scratch" / "png-preview";
    fs::create_directories(d);
    const std::string path = (d / "p.png").string();
    rime::io::writeSrgbPreview(path, 2, 1, {0.18f, 2.0f, -1.0f, 0.0f, 1.0f, 0.5f});
    int w, h, c;
    const auto px = rime::io::readPng(path, w, h, c);
    ASSERT_EQ(px.size(), 6u);
    EXPECT_EQ(px[0], 118);  // round(255 * 0.4614)
    EXPECT_EQ(px[1], 255);
    EXPECT_EQ(px[2], 0);
    EXPECT_EQ(px[4], 255);
    EXPECT_THROW(rime::io::writeSrgbPreview(path, 2, 2, {1.0f}), rime::InputError);
}

}  // namespace
