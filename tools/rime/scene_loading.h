// Loading a scene for a subcommand: every diagnostic printed to stderr in the
// file:line:col form, and an InputError-free way to bail out with exit 2.
#pragma once

#include <optional>
#include <string>

#include "options.h"
#include "scene/scene.h"

namespace rime::cli {

// Loads `path` with the common options' overrides. Prints all diagnostics
// (or why the file cannot be read) and returns nullopt if it is unusable.
std::optional<scene::Scene> loadSceneForCommand(const std::string& path,
                                                const CommonOptions& common,
                                                const std::vector<std::string>& extra = {});

// "file:line:col: error: key: message" for a problem found after loading,
// located at the value that caused it.
std::string sceneValueError(const scene::Scene& s, const std::string& key,
                            const std::string& message);

}  // namespace rime::cli
