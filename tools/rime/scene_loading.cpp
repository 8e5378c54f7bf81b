#include "scene_loading.h"

#include <cstdio>

#include "core/error.h"

namespace rime::cli {

std::optional<scene::Scene> loadSceneForCommand(const std::string& path,
                                                const CommonOptions& common,
                                                const std::vector<std::string>& extra) {
    std::vector<std::string> overrides = sceneOverrides(common);
    overrides.insert(overrides.end(), extra.begin(), extra.end());
    scene::LoadResult r;
    try {
        r = scene::loadScene(path, overrides);
    } catch (const IoError& e) {
        // An unreadable scene is invalid input for the command (exit 2).
        std::fprintf(stderr, "rime: error: %s\n", e.what());
        return std::nullopt;
    }
    if (!r.ok()) {
        const std::string text = scene::formatDiagnostics(r.diagnostics);
        std::fwrite(text.data(), 1, text.size(), stderr);
        return std::nullopt;
    }
    return std::move(r.scene);
}

std::string sceneValueError(const scene::Scene& s, const std::string& key,
                            const std::string& message) {
    scene::Diagnostic d{s.location(key), key, message};
    return d.toString();
}

}  // namespace rime::cli
