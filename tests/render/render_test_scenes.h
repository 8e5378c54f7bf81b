// Small analytic scenes shared by the render tests.
#pragma once

#include <cmath>

#include "render/scene_desc.h"

namespace rime::render::testing {

// A square in the plane z = 0, facing +z, half-extent `h`.
inline MeshDesc groundQuad(double h, int material) {
    MeshDesc m;
    m.positions = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    return m;
}

// pbrt-v4's furnace: camera at the centre of a closed unit sphere, Kd = 0.5.
inline SceneDesc furnaceSphere() {
    SceneDesc s;
    s.materials = {Material::diffuse(Spectrum(0.5))};
    s.spheres.push_back({{0, 0, 0}, 1.0, 0, {}});
    s.camera.position = {0, 0, 0};
    s.camera.lookAt = {0, 0, -1};
    s.camera.verticalFovDegrees = 60;
    return s;
}

// Everything at once, for determinism and smoke tests: a diffuse floor and walls, an ice
// sphere, an emissive sphere, a sun disc, a point light and the environment; thin lens.
inline SceneDesc mixedScene() {
    SceneDesc s;
    s.materials = {Material::diffuse(Spectrum(0.6, 0.5, 0.4)), Material::dielectric(1.31),
                   Material::diffuse(Spectrum(0.2, 0.7, 0.3))};
    s.meshes.push_back(groundQuad(5, 0));
    MeshDesc wall;
    wall.positions = {{-2, 2, 0}, {2, 2, 0}, {2, 2, 3}, {-2, 2, 3}};
    wall.indices = {0, 1, 2, 0, 2, 3};
    wall.material = 2;
    s.meshes.push_back(wall);
    MeshDesc panel;  // emissive quad
    panel.positions = {{-1, -1, 2.5}, {-0.5, -1, 2.5}, {-0.5, -0.5, 2.5}, {-1, -0.5, 2.5}};
    panel.indices = {0, 1, 2, 0, 2, 3};
    panel.emission = Spectrum(4, 3.5, 3);
    s.meshes.push_back(panel);
    s.spheres.push_back({{0, 0, 0.6}, 0.6, 1, {}});
    s.spheres.push_back({{1.2, 0.8, 0.3}, 0.3, 0, Spectrum(2, 2, 5)});
    s.pointLights.push_back({{-1.5, 1, 1.5}, Spectrum(3)});
    s.suns.push_back({{0.3, -0.4, 1}, Spectrum(2, 1.8, 1.5), 0.02});
    s.environment = Spectrum(0.1, 0.15, 0.3);
    s.camera.position = {0, -4, 1.5};
    s.camera.lookAt = {0, 0, 0.6};
    s.camera.verticalFovDegrees = 45;
    s.camera.apertureRadius = 0.02;
    s.camera.focusDistance = 4;
    return s;
}

}  // namespace rime::render::testing
