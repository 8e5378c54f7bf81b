// Shared by the scene tests: diagnostics as the strings a user sees.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace rime::scene::testing {

inline std::vector<std::string> messages(const LoadResult& r) {
    std::vector<std::string> out;
    for (const Diagnostic& d : r.diagnostics) out.push_back(d.toString());
    return out;
}

inline std::string sourcePath(const std::string& relative) {
    return std::string(RIME_SOURCE_DIR) + "/" + relative;
}

}  // namespace rime::scene::testing
