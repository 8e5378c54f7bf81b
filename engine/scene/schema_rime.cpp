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

// The path tracer (`rime render`): camera, image settings and a small set of analytic shapes
// and lights until mesh loading arrives. Radiometry is per linear Rec.709 channel.
void declareCamera(TableSchema& root) {
    TableSchema& s = root.addTable("camera", "The camera of `rime render`: pinhole or thin lens.");
    s.addVec3("position", {0, -4, 1}, "Centre of the lens.").units("m");
    s.addVec3("look_at", {0, 0, 0.5}, "Point the camera looks at.").units("m");
    s.addVec3("up", {0, 0, 1}, "Direction that appears upward in the image.");
    s.addFloat("fov", 40, "Vertical field of view.").units("deg").above(0).below(180);
    s.addFloat("aperture", 0, "Lens radius; 0 is a pinhole (everything sharp).")
        .units("m")
        .min(0)
        .max(kMaxLength);
    s.addFloat("focus_distance", 4, "Distance along the view axis that is in focus.")
        .units("m")
        .above(0)
        .max(kMaxLength);
}

void declareRender(TableSchema& root) {
    TableSchema& s = root.addTable("render", "Path-traced images (`rime render`).");
    s.addInt("width", 640, "Image width.").units("px").range(1, 16384);
    s.addInt("height", 360, "Image height.").units("px").range(1, 16384);
    s.addInt("spp", 64, "Samples per pixel.").range(1, 1 << 20);
    s.addInt("max_depth", 8, "Most scattering events per path.").range(0, 1024);
    s.addPath("output", "out/render.####.exr", "OpenEXR file per frame.");
    s.addVec3("environment", {0, 0, 0},
              "Uniform radiance arriving from every direction that escapes the scene.")
        .units("W/(m2 sr)")
        .min(0);
    s.addString("embree_config", "",
                "Embree device configuration, e.g. \"isa=avx2\" to pin the BVH layout so "
                "images match across CPUs.");

    TableSchema& m = s.addTableArray("materials", "Materials, referred to by name.");
    m.addString("name", "", "Name that shapes use to refer to it.").required();
    m.addEnum("type", {"diffuse", "dielectric", "soap_film"}, "diffuse",
              "\"diffuse\" (Lambertian), \"dielectric\" (smooth glass or ice, exact Fresnel) "
              "or \"soap_film\" (free-standing thin film: Airy reflection and straight-through "
              "transmission, RGB mode).");
    m.addVec3("albedo", {0.5, 0.5, 0.5}, "Diffuse reflectance per channel.").min(0).max(1);
    m.addFloat("ior", 1.31, "Dielectric index of refraction (ice 1.31).").above(0).max(10);
    m.addFloat("film_ior", 1.33, "Soap film: the film's index (water 1.33); air on both sides.")
        .above(1)
        .max(3);
    m.addFloat("thickness", 500e-9, "Soap film: thickness (uniform for now).")
        .units("m")
        .min(0)
        .max(1.5e-6)
        .note("the RGB film table covers 0 to 1.5 µm");

    TableSchema& sp = s.addTableArray("spheres", "Analytic spheres.");
    sp.addVec3("center", {0, 0, 0}, "Centre.").units("m");
    sp.addFloat("radius", 1, "Radius.").units("m").above(0).max(kMaxLength);
    sp.addString("material", "", "Name of a material in render.materials.").required();
    sp.addVec3("emission", {0, 0, 0}, "Emitted radiance (both sides); > 0 makes an area light.")
        .units("W/(m2 sr)")
        .min(0);

    TableSchema& q = s.addTableArray(
        "quads", "Parallelograms corner + s·edge_u + t·edge_v, s, t in [0, 1] (ground, panels).");
    q.addVec3("corner", {-1, -1, 0}, "One corner.").units("m");
    q.addVec3("edge_u", {2, 0, 0}, "First edge from the corner.").units("m");
    q.addVec3("edge_v", {0, 2, 0}, "Second edge from the corner.").units("m");
    q.addString("material", "", "Name of a material in render.materials.").required();
    q.addVec3("emission", {0, 0, 0}, "Emitted radiance (both sides); > 0 makes an area light.")
        .units("W/(m2 sr)")
        .min(0);

    TableSchema& l = s.addTableArray("lights", "Point lights and suns.");
    l.addEnum("type", {"point", "sun"}, "sun", "\"point\" (isotropic) or \"sun\" (directional).");
    l.addVec3("position", {0, 0, 2}, "Point light position.").units("m");
    l.addVec3("direction", {0, 0, 1}, "Sun: direction from the scene towards the sun.");
    l.addVec3("intensity", {1, 1, 1}, "Point light radiant intensity.").units("W/sr").min(0);
    l.addVec3("irradiance", {1, 1, 1}, "Sun: irradiance on a surface facing it.")
        .units("W/m2")
        .min(0);
    l.addFloat("angular_radius", 0.00465, "Sun: angular radius of its disc; 0 is a delta light.")
        .units("rad")
        .min(0)
        .below(1.5);
}

// The vibrated box of Berzi, Vescovi & Nadler 2025 (`rime granular`, docs/granular-usage.md).
// Its quantities are dimensionless in the paper's units (d_v, lambda omega, rho_p), not SI:
// the model has no other scale, so a scene states them exactly as the paper does.
void declareGranular(TableSchema& root) {
    TableSchema& s = root.addTable(
        "granular",
        "Steady Q-tensor/kinetic-theory fields of vibrated uniaxial grains in a quasi-2-D box "
        "whose walls normal to y vibrate (`rime granular`; other commands ignore this section). "
        "Units: lengths in d_v, T in (λω)², p in ρ_p(λω)².");
    s.addFloat("shape_factor", 0, "r_g = (l − d)/(l + d): 0 sphere, > 0 prolate, < 0 oblate.")
        .above(-1)
        .below(1);
    s.addFloat("restitution", 0.95, "e_n, particle-particle normal restitution coefficient.")
        .above(0)
        .max(1);
    s.addFloat("wall_restitution", 0.95, "e_w, particle-wall restitution coefficient.")
        .above(0)
        .max(1);
    s.addFloat("lx", 10, "Box length along x (between the static walls).")
        .units("d_v")
        .above(0)
        .max(1e4);
    s.addFloat("ly", 10, "Box length along y (between the vibrating walls).")
        .units("d_v")
        .above(0)
        .max(1e4);
    // 5 is the solver's smallest grid: fewer nodes leave no interior between the wall rows.
    s.addInt("nx", 41, "Grid nodes along x, walls included.").range(5, 4097);
    s.addInt("ny", 41, "Grid nodes along y, walls included.").range(5, 4097);
    s.addFloat("b_over_alpha", 0, "b̃/α̃ of the Landau-de Gennes bulk term (2.13).")
        .min(0)
        .max(1e3);
    s.addFloat("c_over_alpha", 0, "c̃/α̃ of the Landau-de Gennes bulk term (2.13).")
        .min(0)
        .max(1e3);
    s.addFloat("delta", 0.3, "δ, the orientational correlation length of (2.13).")
        .units("d_v")
        .above(0)
        .max(1e3);
    s.addFloat("gamma", 0.1, "γ, the anchoring length of the wall condition (2.23).")
        .units("d_v")
        .above(0)
        .max(1e3);
    s.addFloat("varphi", 0, "φ, the coupling of orientation to shear in (2.12).")
        .min(-1)
        .max(1)
        .note("the solver supports only φ = 0 so far");
    s.addFloat("mean_volume_fraction", 0.4,
               "ν̄, the area average of ν that pressure_mode = \"solve\" matches.")
        .above(0)
        .below(0.64)
        .note("random close packing bounds the Carnahan-Starling expansion (2.17)");
    s.addEnum("pressure_mode", {"solve", "given"}, "solve",
              "\"solve\": p such that the area average of ν is mean_volume_fraction; "
              "\"given\": p = pressure.");
    s.addFloat("pressure", 0.18, "p when pressure_mode = \"given\".")
        .units("ρ_p(λω)²")
        .above(0)
        .max(1e6);
    s.addEnum("initial_alignment", {"isotropic", "x", "y", "z"}, "isotropic",
              "Start of the orientation solve: Q = 0, or a weak uniaxial seed along an axis "
              "(to find other stable solutions).");
    s.addBool("diagonal_only", false,
              "Solve only the diagonal of Q (off-diagonals held at 0), for scenes whose "
              "symmetry makes Q diagonal.");
    s.addFloat("tolerance", 1e-10, "Newton stops when the max-norm residual falls below this "
                                   "fraction of its initial value.")
        .above(0)
        .below(1);
    s.addInt("max_iterations", 200, "Most Newton (pseudo-time) steps per solve.")
        .range(1, 100000);
    s.addFloat("pseudo_time_step", 0.1,
               "First pseudo-time step of the continuation from the start; smaller follows "
               "the relaxation (2.2) more closely (it can select the branch).")
        .above(0)
        .max(1e12);
}

TableSchema buildRimeSchema() {
    TableSchema root("", "Keys outside any `[section]`.");
    declareTopLevel(root);
    declareScene(root);
    declareScatter(root);
    declareNeighbours(root);
    declareOutput(root);
    declareCamera(root);
    declareRender(root);
    declareGranular(root);
    root.checkDefaults();
    return root;
}

}  // namespace

const TableSchema& rimeSchema() {
    static const TableSchema schema = buildRimeSchema();
    return schema;
}

}  // namespace rime::scene
