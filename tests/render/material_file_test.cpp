// Scene-file keys of the microfacet materials and film modes (render/scene_from_file.cpp).
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "render/scene_from_file.h"
#include "scene/scene.h"

namespace {
using namespace rime::render;

SceneDesc parse(const std::string& text) {
    auto r = rime::scene::loadSceneFromString(text, "m.toml");
    if (!r.ok()) throw rime::InputError(rime::scene::formatDiagnostics(r.diagnostics));
    return sceneDescFromScene(*r.scene);
}

TEST(MaterialFile, MicrofacetMaterialsAndFilmModesParse) {
    const SceneDesc d = parse(R"(
[[render.materials]]
name = "ice"
type = "dielectric"
roughness = 0.3
[[render.materials]]
name = "wire"
type = "conductor"
metal = "gold"
roughness = 0.2
[[render.materials]]
name = "custom"
type = "conductor"
metal = "custom"
eta = [0.5, 0.6, 0.7]
k = [3, 2, 1]
[[render.materials]]
name = "ground"
type = "plastic"
albedo = [0.2, 0.3, 0.4]
roughness = 0.5
coat_ior = 1.6
[[render.materials]]
name = "film"
type = "soap_film"
film_mode = "spectral"
)");
    ASSERT_EQ(d.materials.size(), 5u);
    EXPECT_EQ(d.materials[0].type, MaterialType::Dielectric);
    EXPECT_DOUBLE_EQ(d.materials[0].ior, 1.31);
    EXPECT_DOUBLE_EQ(d.materials[0].roughness, 0.3);
    ConductorIor gold;
    ASSERT_TRUE(conductorPreset("gold", gold));
    EXPECT_EQ(d.materials[1].type, MaterialType::Conductor);
    EXPECT_DOUBLE_EQ(d.materials[1].conductor.k.g, gold.k.g);
    EXPECT_DOUBLE_EQ(d.materials[2].conductor.eta.b, 0.7);
    EXPECT_DOUBLE_EQ(d.materials[2].conductor.k.r, 3);
    EXPECT_EQ(d.materials[3].type, MaterialType::Plastic);
    EXPECT_DOUBLE_EQ(d.materials[3].ior, 1.6);
    EXPECT_NEAR(d.materials[3].coatInternalReflectance, internalDiffuseReflectance(1.6), 1e-15);
    EXPECT_EQ(d.materials[4].filmMode, FilmMode::Spectral);
    for (const Material& m : d.materials) EXPECT_NO_THROW(validateMaterial(m));
}

TEST(MaterialFile, RenderWideFilmModeOverridesTheMaterials) {
    const std::string films =
        "[[render.materials]]\nname = \"a\"\ntype = \"soap_film\"\nfilm_mode = \"spectral\"\n"
        "[[render.materials]]\nname = \"b\"\ntype = \"soap_film\"\n";
    const SceneDesc keep = parse(films);
    EXPECT_EQ(keep.materials[0].filmMode, FilmMode::Spectral);
    EXPECT_EQ(keep.materials[1].filmMode, FilmMode::Rgb);
    const SceneDesc spectral = parse("[render]\nfilm_mode = \"spectral\"\n" + films);
    EXPECT_EQ(spectral.materials[1].filmMode, FilmMode::Spectral);
    const SceneDesc rgb = parse("[render]\nfilm_mode = \"rgb\"\n" + films);
    EXPECT_EQ(rgb.materials[0].filmMode, FilmMode::Rgb);
}

TEST(MaterialFile, BadValuesAreLocated) {
    try {
        parse("[[render.materials]]\nname = \"a\"\ntype = \"plastic\"\nroughness = 1.5\n");
        FAIL();
    } catch (const rime::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("m.toml:4:"), std::string::npos) << e.what();
    }
    try {
        parse("[[render.materials]]\nname = \"a\"\ntype = \"conductor\"\nmetal = \"tin\"\n");
        FAIL();
    } catch (const rime::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("m.toml:4:"), std::string::npos) << e.what();
    }
    try {
        parse("[[render.materials]]\nname = \"f\"\ntype = \"soap_film\"\nfilm_mode = \"hero\"\n");
        FAIL();
    } catch (const rime::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("m.toml:4:"), std::string::npos) << e.what();
    }
}

}  // namespace
