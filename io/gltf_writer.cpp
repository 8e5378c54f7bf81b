#include "io/gltf_writer.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/atomic_file.h"
#include "core/error.h"

namespace rime::io {

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67u;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534Au;
constexpr uint32_t kChunkBin = 0x004E4942u;
constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

[[noreturn]] void bad(const std::string& what) { throw InputError("glTF mesh: " + what); }

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x",
                          static_cast<unsigned>(static_cast<unsigned char>(c)));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string metaJson(const MetaValue& v) {
    if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
    if (const auto* s = std::get_if<std::string>(&v)) return quoted(*s);
    const std::string t = metaValueToString(v);
    // Non-finite numbers are not JSON: as strings.
    if (std::holds_alternative<float>(v) || std::holds_alternative<double>(v)) {
        const double d =
            std::holds_alternative<float>(v) ? std::get<float>(v) : std::get<double>(v);
        if (!std::isfinite(d)) return quoted(t);
    }
    return t;
}

bool validAttributeName(const std::string& n) {
    if (n.size() < 2 || n[0] != '_') return false;
    for (char c : n)
        if (!(c == '_' || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
              (c >= '0' && c <= '9')))
            return false;
    return true;
}

void appendBytes(std::string& bin, const void* data, std::size_t bytes) {
    bin.append(static_cast<const char*>(data), bytes);
    while (bin.size() % 4 != 0) bin.push_back('\0');
}

void appendU32(std::string& s, uint32_t v) {
    char b[4];
    std::memcpy(b, &v, 4);  // little-endian hosts only (as the reader in render/)
    s.append(b, 4);
}

}  // namespace

std::string encodeGlb(const GltfMesh& mesh) {
    const std::size_t n = mesh.positions.size();
    if (n == 0 || mesh.indices.empty() || mesh.indices.size() % 3 != 0)
        bad("'" + mesh.name + "' needs vertices and a multiple of 3 indices");
    if (n > std::numeric_limits<uint32_t>::max()) bad("too many vertices");
    if (!mesh.normals.empty() && mesh.normals.size() != n) bad("one normal per vertex expected");
    for (uint32_t i : mesh.indices)
        if (i >= n)
            bad("index " + std::to_string(i) + " out of range (" + std::to_string(n) +
                " vertices)");
    auto finite = [](const core::Vec3f& v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    for (std::size_t i = 0; i < n; ++i)
        if (!finite(mesh.positions[i]) || (!mesh.normals.empty() && !finite(mesh.normals[i])))
            bad("non-finite position or normal at vertex " + std::to_string(i));
    for (const auto& [name, values] : mesh.scalarAttributes) {
        if (!validAttributeName(name))
            bad("attribute name '" + name + "' must start with '_' and hold letters, digits, '_'");
        if (values.size() != n) bad("attribute '" + name + "' needs one value per vertex");
        for (std::size_t i = 0; i < n; ++i)
            if (!std::isfinite(values[i]))
                bad("attribute '" + name + "' is not finite at vertex " + std::to_string(i));
    }

    core::Vec3f lo = mesh.positions[0], hi = mesh.positions[0];
    for (const core::Vec3f& p : mesh.positions) {
        lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y), std::fmin(lo.z, p.z)};
        hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y), std::fmax(hi.z, p.z)};
    }

    // BIN chunk: positions, normals, the scalars, indices; each view 4-aligned.
    std::string bin;
    struct View {
        std::size_t offset, length;
        int target;
    };
    std::vector<View> views;
    auto addView = [&](const void* data, std::size_t bytes, int target) {
        views.push_back({bin.size(), bytes, target});
        appendBytes(bin, data, bytes);
        return views.size() - 1;
    };
    std::string accessors, attributes;
    int accessorCount = 0;
    auto addAccessor = [&](std::size_t view, int componentType, std::size_t count, const char* type,
                           const std::string& minMax) {
        if (accessorCount > 0) accessors += ",";
        accessors += "{\"bufferView\":" + std::to_string(view) +
                     ",\"componentType\":" + std::to_string(componentType) +
                     ",\"count\":" + std::to_string(count) + ",\"type\":\"" + type + "\"" + minMax +
                     "}";
        return accessorCount++;
    };
    auto addAttribute = [&](const std::string& name, int accessor) {
        if (!attributes.empty()) attributes += ",";
        attributes += quoted(name) + ":" + std::to_string(accessor);
    };
    const std::string posMinMax = ",\"min\":[" + number(lo.x) + "," + number(lo.y) + "," +
                                  number(lo.z) + "],\"max\":[" + number(hi.x) + "," + number(hi.y) +
                                  "," + number(hi.z) + "]";
    addAttribute("POSITION", addAccessor(addView(mesh.positions.data(), n * 12, kArrayBuffer),
                                         kFloat, n, "VEC3", posMinMax));
    if (!mesh.normals.empty())
        addAttribute("NORMAL", addAccessor(addView(mesh.normals.data(), n * 12, kArrayBuffer),
                                           kFloat, n, "VEC3", ""));
    for (const auto& [name, values] : mesh.scalarAttributes)
        addAttribute(name, addAccessor(addView(values.data(), n * 4, kArrayBuffer), kFloat, n,
                                       "SCALAR", ""));
    const int indexAccessor =
        addAccessor(addView(mesh.indices.data(), mesh.indices.size() * 4, kElementArrayBuffer),
                    kUnsignedInt, mesh.indices.size(), "SCALAR", "");

    std::string viewsJson;
    for (std::size_t v = 0; v < views.size(); ++v) {
        if (v > 0) viewsJson += ",";
        viewsJson += "{\"buffer\":0,\"byteOffset\":" + std::to_string(views[v].offset) +
                     ",\"byteLength\":" + std::to_string(views[v].length) +
                     ",\"target\":" + std::to_string(views[v].target) + "}";
    }
    std::string extras;
    for (const auto& [key, value] : mesh.extras) {
        if (!extras.empty()) extras += ",";
        extras += quoted(key) + ":" + metaJson(value);
    }
    std::string json = "{\"asset\":{\"version\":\"2.0\",\"generator\":\"rime\"";
    if (!extras.empty()) json += ",\"extras\":{" + extras + "}";
    json += "},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"name\":" +
            quoted(mesh.name) + "}],\"meshes\":[{\"name\":" + quoted(mesh.name) +
            ",\"primitives\":[{\"attributes\":{" + attributes +
            "},\"indices\":" + std::to_string(indexAccessor) + ",\"mode\":4}]}],\"accessors\":[" +
            accessors + "],\"bufferViews\":[" + viewsJson +
            "],\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) + "}]}";
    while (json.size() % 4 != 0) json.push_back(' ');

    std::string out;
    const std::size_t total = 12 + 8 + json.size() + 8 + bin.size();
    if (total > std::numeric_limits<uint32_t>::max()) bad("the file would exceed 4 GiB");
    out.reserve(total);
    appendU32(out, kGlbMagic);
    appendU32(out, 2);
    appendU32(out, static_cast<uint32_t>(total));
    appendU32(out, static_cast<uint32_t>(json.size()));
    appendU32(out, kChunkJson);
    out += json;
    appendU32(out, static_cast<uint32_t>(bin.size()));
    appendU32(out, kChunkBin);
    out += bin;
    return out;
}

void writeGlb(const std::string& path, const GltfMesh& mesh) {
    core::writeFileAtomically(path, encodeGlb(mesh));
}

}  // namespace rime::io
