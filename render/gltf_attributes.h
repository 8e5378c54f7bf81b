// One custom vertex attribute of a glTF 2 file (.gltf with external or data-URI buffers, or
// .glb), read directly because assimp does not import application-specific attributes such as
// "_THICKNESS". Returns every primitive's positions (mesh space) and the scalar attribute per
// vertex, so the mesh loader can match them to assimp's vertices by position.
#pragma once

#include <string>
#include <vector>

namespace rime::render {

struct GltfVertexAttribute {
    std::vector<float> positions;  // 3 per vertex
    std::vector<double> values;    // 1 per vertex
};

// Empty when no primitive has the attribute. Throws IoError for an unreadable or malformed
// file, or an attribute that is not a float SCALAR accessor.
GltfVertexAttribute readGltfVertexAttribute(const std::string& path, const std::string& name);

}  // namespace rime::render
