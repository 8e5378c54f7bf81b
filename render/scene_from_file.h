// From a loaded scene file (the `camera` and `render` sections, docs/scene-format.md) to the
// renderer's plain description and settings.
#pragma once

#include "render/renderer.h"
#include "render/scene_desc.h"
#include "scene/scene.h"

namespace rime::render {

// Throws InputError, located at the offending value ("file:line:col: error: key: ..."), for
// problems the schema cannot see: unknown or duplicate material names, degenerate quads.
SceneDesc sceneDescFromScene(const scene::Scene& scene);

// width, height, spp, max_depth and the seed (scene.seed); progress on.
RenderSettings renderSettingsFromScene(const scene::Scene& scene);

}  // namespace rime::render
