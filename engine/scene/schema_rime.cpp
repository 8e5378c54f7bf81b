// rime's scene sections. Adding a section: write a declareX() below and call
// it from rimeSchema(); loading, validation, defaults and the reference in
// docs/scene-format.md follow from the declaration (then regenerate the
// docs: see docs/scene-format.md).
#include <cstdint>
#include <limits>
#include <string>

#include "scene/schema.h"

namespace rime::scene {

namespace {

// Lengths are metres. Their upper bound is a sanity limit, not physics:
// nothing in a shot is kilometres across, so such a value is a slip.
constexpr double kMaxLength = 1e3;

void declareTopLevel(TableSchema& root) {
    root.addInt("version", kSceneFormatVersion,
                "Scene format version. Optional; files should state it so that a later rime "
                "can migrate them.")
        .range(1, kSceneFormatVersion)
        .note("this rime reads scene format version " + std::to_string(kSceneFormatVersion) +
              " and older; a newer file needs a newer rime");
}

void declareScene(TableSchema& root) {
    TableSchema& s = root.addTable("scene", "What to run, and when.");
    s.addString("name", "untitled", "Label for logs and output metadata.");
    s.addInt("seed", 0, "Seed of all random draws (scatter positions, jitter).")
        .range(0, std::numeric_limits<int64_t>::max());
    s.addFloat("frame_rate", 24, "Frames per second: frame f is at time f / frame_rate.")
        .units("1/s")
        .above(0)
        .max(1000);
    s.addFrameRange("frames", "1-1", "Frames to compute: A, A-B or A-BxS items, comma-separated.");
    s.addEnum("device", {"cpu", "cuda"}, "cpu",
              "Where to compute; \"cuda\" needs a CUDA build and a GPU.");
}

void declareScatter(TableSchema& root) {
    TableSchema& s = root.addTable("scatter", "Points scattered on a shape, anew each frame.");
    s.addEnum("shape", {"sphere", "box", "plane"}, "sphere",
              "Shape the points are scattered on: a sphere's surface, a box's volume, or a "
              "square in the plane z = center.z.");
    s.addInt("count", 100000, "Points per frame.").range(1, 100'000'000);
    s.addFloat("size", 0.05, "Sphere radius, or half-extent of the box or plane.")
        .units("m")
        .above(0)
        .max(kMaxLength);
    s.addVec3("center", {0, 0, 0}, "Centre of the shape.").units("m");
    s.addFloat("jitter", 0, "Amplitude of a random per-frame displacement of each point.")
        .units("m")
        .min(0)
        .max(kMaxLength);
    s.addFloat("spin", 0.25, "Rotation rate about +z through the centre; gives the velocity v.")
        .units("rev/s")
        .min(-1000)
        .max(1000);
}

void declareNeighbours(TableSchema& root) {
    TableSchema& s = root.addTable("neighbours", "Neighbourhood density of the points.");
    s.addFloat("radius", 0.005, "Search radius: a point's density counts the points within it.")
        .units("m")
        .above(0)
        .max(kMaxLength);
}

void declareOutput(TableSchema& root) {
    TableSchema& s = root.addTable(
        "output", "Per-frame caches, named by frame patterns such as `points.####.vdb`.");
    s.addPath("points", "out/points.####.vdb", "VDB point cache per frame.");
    s.addPath("volumes", "",
              "VDB volume per frame with a float grid `density` and a vec3 grid `v`; "
              "\"\" writes none.");
    s.addFloat("voxel_size", 0.002, "Voxel edge length of the volumes.")
        .units("m")
        .above(0)
        .max(kMaxLength);
}

TableSchema buildRimeSchema() {
    TableSchema root("", "Keys outside any `[section]`.");
    declareTopLevel(root);
    declareScene(root);
    declareScatter(root);
    declareNeighbours(root);
    declareOutput(root);
    root.checkDefaults();
    return root;
}

}  // namespace

const TableSchema& rimeSchema() {
    static const TableSchema schema = buildRimeSchema();
    return schema;
}

}  // namespace rime::scene
