// What to render, as plain data: camera, materials, shapes and lights. Builders (scene files,
// tests, tools) fill it; RenderScene (render_scene.h) validates it and prepares the BVH and
// light sampling. Units: metres; radiance W·m⁻²·sr⁻¹, intensity W·sr⁻¹, irradiance W·m⁻²
// (per RGB channel, linear Rec.709).
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "render/bsdf.h"
#include "render/camera.h"
#include "render/spectrum.h"

namespace rime::render {

using core::Vec3d;

struct MeshDesc {
    std::vector<Vec3d> positions;
    std::vector<uint32_t> indices;  // three per triangle
    int material = 0;               // index into SceneDesc::materials
    Spectrum emission;              // > 0: a two-sided area light of this radiance
};

struct SphereDesc {
    Vec3d centre;
    double radius = 1;
    int material = 0;
    Spectrum emission;  // > 0: area light (two-sided: the inside emits too)
};

// Isotropic point light (delta position).
struct PointLight {
    Vec3d position;
    Spectrum intensity;
};

// Sun: light arriving from `direction` (pointing from the scene towards the sun).
// angularRadius 0 is a delta light; > 0 a uniform disc of that angular radius (radians),
// whose radiance is chosen so that the irradiance on a surface facing it equals `irradiance`.
struct DirectionalLight {
    Vec3d direction{0, 0, 1};
    Spectrum irradiance;
    double angularRadius = 0;
};

struct SceneDesc {
    CameraDesc camera;
    std::vector<Material> materials;
    std::vector<MeshDesc> meshes;
    std::vector<SphereDesc> spheres;
    std::vector<PointLight> pointLights;
    std::vector<DirectionalLight> suns;
    Spectrum environment;  // uniform radiance from every direction that escapes
};

}  // namespace rime::render
