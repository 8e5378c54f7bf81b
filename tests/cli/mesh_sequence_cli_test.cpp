// `rime render` with a per-frame mesh sequence (render.meshes.file with a frame placeholder, as
// the film simulator's film_surface.####.glb): each frame loads its own file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "run_rime.h"

namespace {

using rime::testing::Result;
using rime::testing::run;
namespace fs = std::filesystem;

// A 0.2 m square film facing the camera (-y), with a uniform vertex thickness (nm).
void writeQuad(const fs::path& p, double nm) {
    std::ofstream f(p);
    f << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nproperty float thickness\nelement face 2\n"
         "property list uchar int vertex_indices\nend_header\n";
    f << "-0.1 0 -0.1 " << nm << "\n0.1 0 -0.1 " << nm << "\n0.1 0 0.1 " << nm << "\n-0.1 0 0.1 "
      << nm << "\n3 0 1 2\n3 0 2 3\n";
}

TEST(MeshSequenceCli, EachFrameLoadsItsOwnMeshFile) {
    const fs::path d = rime::testing::scratch("render-mesh-sequence");
    writeQuad(d / "quad.0001.ply", 300);
    writeQuad(d / "quad.0002.ply", 700);
    const fs::path scene = d / "sequence.toml";
    std::ofstream(scene) << "version = 1\n[scene]\nname = \"sequence\"\n"
                            "[camera]\nposition = [0, -1, 0]\nlook_at = [0, 0, 0]\nup = [0, 0, 1]\n"
                            "[render]\nenvironment = [1, 1, 1]\n"
                            "[[render.materials]]\nname = \"film\"\ntype = \"soap_film\"\n"
                            "[[render.meshes]]\nfile = \"" +
                                (d / "quad.####.ply").string() + "\"\nmaterial = \"film\"\n";
    const std::string common = "render '" + scene.string() +
                               "' --set render.width=16 --set render.height=12 "
                               "--spp 2 --quiet -o '" +
                               (d / "f.####.exr").string() + "' ";
    const Result ok = run(common + "--frames 1-2", d);
    ASSERT_EQ(ok.code, 0) << ok.err;
    EXPECT_TRUE(fs::exists(d / "f.0001.exr"));
    EXPECT_TRUE(fs::exists(d / "f.0002.exr"));
    // Frame 3 has no mesh file: rendering it is an error naming the file of that frame (a
    // scene built once, from frame 1's file, would render it without complaint).
    const Result missing = run(common + "--frames 1-3", d);
    EXPECT_NE(missing.code, 0);
    EXPECT_NE(missing.err.find("quad.0003.ply"), std::string::npos) << missing.err;
    EXPECT_FALSE(fs::exists(d / "f.0003.exr"));
}

}  // namespace
