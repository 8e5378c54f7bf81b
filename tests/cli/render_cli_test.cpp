// End-to-end checks of `rime render` files: the EXR a farm writes must not depend on how many
// threads rendered it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli/run_rime.h"

namespace fs = std::filesystem;

namespace {

using rime::testing::Result;
using rime::testing::run;
using rime::testing::slurp;

// The one header value that must differ between runs: wall-clock render time, a double
// attribute `rime/renderTime` (name, NUL, type "double", NUL, 4-byte size, 8-byte value).
size_t renderTimeValueOffset(const std::string& exr) {
    const std::string tag = std::string("rime/renderTime") + '\0' + "double" + '\0';
    const size_t at = exr.find(tag);
    return at == std::string::npos ? at : at + tag.size() + 4;
}

TEST(RenderCli, ThreadCountDoesNotChangeTheExr) {
    const fs::path d = rime::testing::scratch("render-threads");
    const std::string common =
        "render scenes/render/soap_bubble.toml --set render.width=48 --set render.height=36 "
        "--spp 8 --quiet ";
    const Result one = run(common + "--threads 1 -o '" + (d / "a.####.exr").string() + "'", d);
    ASSERT_EQ(one.code, 0) << one.err;
    const Result two = run(common + "--threads 2 -o '" + (d / "b.####.exr").string() + "'", d);
    ASSERT_EQ(two.code, 0) << two.err;
    std::string a = slurp(d / "a.0001.exr"), b = slurp(d / "b.0001.exr");
    ASSERT_GT(a.size(), 1000u);
    ASSERT_EQ(a.size(), b.size());
    const size_t at = renderTimeValueOffset(a);
    ASSERT_NE(at, std::string::npos) << "no rime/renderTime attribute";
    ASSERT_EQ(at, renderTimeValueOffset(b));
    // Every byte but the render time's: pixels (all channels, compressed), camera, spp, seed.
    a.replace(at, 8, 8, '\0');
    b.replace(at, 8, 8, '\0');
    EXPECT_TRUE(a == b) << "the EXRs differ beyond rime/renderTime";
}

}  // namespace
