// Triangle meshes from files (OBJ, PLY, glTF 2 and whatever else assimp reads). assimp is
// included by mesh_loader.cpp only.
//
// Every mesh of the file is flattened into one triangle list with its node transforms applied
// (so a glTF scene graph arrives in the file's own world space); points and lines are
// dropped. Vertex normals are kept when the file has them (smooth shading), never generated.
// A per-vertex film thickness in nanometres is read when present: the PLY vertex property
// "thickness" or the glTF vertex attribute "_THICKNESS" (assimp imports neither, so both are
// read from the file directly and matched to assimp's vertices by position, to rounding).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/vec.h"

namespace rime::render {

using core::Vec3d;

struct LoadedMesh {
    std::vector<Vec3d> positions;
    std::vector<uint32_t> indices;  // three per triangle
    std::vector<Vec3d> normals;     // per vertex, unit; empty when the file has none
    std::vector<double> thickness;  // per vertex, nm; empty when the file has none
};

// Throws IoError naming the file when it is missing, unreadable, corrupt or has no triangles.
LoadedMesh loadMesh(const std::string& path);

}  // namespace rime::render
