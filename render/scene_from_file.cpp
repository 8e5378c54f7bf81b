#include "render/scene_from_file.h"

#include <map>
#include <string>

#include "core/error.h"
#include "scene/diagnostic.h"

namespace rime::render {

namespace {

Spectrum spectrumOf(const Vec3d& v) { return {v.x, v.y, v.z}; }

[[noreturn]] void fail(const scene::Table& t, const char* key, const std::string& message) {
    throw InputError(scene::formatDiagnostics({t.diagnostic(key, message)}));
}

}  // namespace

SceneDesc sceneDescFromScene(const scene::Scene& sc) {
    SceneDesc d;
    d.camera.position = sc.getVec3("camera.position");
    d.camera.lookAt = sc.getVec3("camera.look_at");
    d.camera.up = sc.getVec3("camera.up");
    d.camera.verticalFovDegrees = sc.getFloat("camera.fov");
    d.camera.apertureRadius = sc.getFloat("camera.aperture");
    d.camera.focusDistance = sc.getFloat("camera.focus_distance");
    d.environment = spectrumOf(sc.getVec3("render.environment"));

    std::map<std::string, int, std::less<>> byName;
    for (const scene::Table& m : sc.getTables("render.materials")) {
        const std::string& name = m.getString("name");
        if (name.empty()) fail(m, "name", "a material needs a non-empty name");
        if (!byName.emplace(name, static_cast<int>(d.materials.size())).second)
            fail(m, "name", "material \"" + name + "\" is defined twice");
        const std::string& type = m.getString("type");
        if (type == "dielectric")
            d.materials.push_back(Material::dielectric(m.getFloat("ior")));
        else if (type == "soap_film")
            d.materials.push_back(
                Material::soapFilm(m.getFloat("thickness"), m.getFloat("film_ior")));
        else
            d.materials.push_back(Material::diffuse(spectrumOf(m.getVec3("albedo"))));
    }
    auto materialOf = [&](const scene::Table& t) {
        const std::string& name = t.getString("material");
        const auto it = byName.find(name);
        if (it == byName.end()) fail(t, "material", "no material is named \"" + name + "\"");
        return it->second;
    };
    for (const scene::Table& s : sc.getTables("render.spheres"))
        d.spheres.push_back({s.getVec3("center"), s.getFloat("radius"), materialOf(s),
                             spectrumOf(s.getVec3("emission"))});
    for (const scene::Table& q : sc.getTables("render.quads")) {
        const Vec3d c = q.getVec3("corner"), u = q.getVec3("edge_u"), v = q.getVec3("edge_v");
        if (!(length(cross(u, v)) > 0)) fail(q, "edge_v", "the quad's edges are parallel");
        MeshDesc mesh;
        mesh.positions = {c, c + u, c + u + v, c + v};
        mesh.indices = {0, 1, 2, 0, 2, 3};
        mesh.material = materialOf(q);
        mesh.emission = spectrumOf(q.getVec3("emission"));
        d.meshes.push_back(std::move(mesh));
    }
    for (const scene::Table& l : sc.getTables("render.lights")) {
        if (l.getString("type") == "point") {
            d.pointLights.push_back({l.getVec3("position"), spectrumOf(l.getVec3("intensity"))});
        } else {
            const Vec3d dir = l.getVec3("direction");
            if (!(length(dir) > 0)) fail(l, "direction", "the sun's direction is zero");
            d.suns.push_back({dir, spectrumOf(l.getVec3("irradiance")),
                              l.getFloat("angular_radius")});
        }
    }
    return d;
}

RenderSettings renderSettingsFromScene(const scene::Scene& sc) {
    RenderSettings rs;
    rs.width = static_cast<int>(sc.getInt("render.width"));
    rs.height = static_cast<int>(sc.getInt("render.height"));
    rs.spp = static_cast<int>(sc.getInt("render.spp"));
    rs.maxDepth = static_cast<int>(sc.getInt("render.max_depth"));
    rs.seed = static_cast<uint64_t>(sc.getInt("scene.seed"));
    return rs;
}

}  // namespace rime::render
