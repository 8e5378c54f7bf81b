// From a loaded scene file (the `camera` and `render` sections, docs/scene-format.md) to the
// renderer's plain description and settings.
#pragma once

#include "render/renderer.h"
#include "render/scene_desc.h"
#include "scene/scene.h"

namespace rime::render {

// Throws InputError, located at the offending value ("file:line:col: error: key: ..."), for
// problems the schema cannot see: unknown or duplicate material names, degenerate quads.
// A mesh file (render.meshes.file) may be a per-frame sequence with a frame placeholder
// (`out/film/film_surface.####.glb`, as the film simulator writes): `frame` picks the file.
SceneDesc sceneDescFromScene(const scene::Scene& scene, int frame);
// The same for the first frame of scene.frames (frame 1 if they do not parse).
SceneDesc sceneDescFromScene(const scene::Scene& scene);

// True when some mesh file is a per-frame sequence, so that the geometry changes from frame to
// frame and the scene must be rebuilt for each.
bool sceneHasFrameSequences(const scene::Scene& scene);

// width, height, spp, max_depth and the seed (scene.seed); progress on.
RenderSettings renderSettingsFromScene(const scene::Scene& scene);

}  // namespace rime::render
