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
    s.addEnum("film_mode", {"material", "rgb", "spectral"}, "material",
              "Soap-film colour mode for the whole render: \"material\" keeps each "
              "material's film_mode; \"rgb\" or \"spectral\" overrides them all (e.g. "
              "--set render.film_mode=spectral for a reference).");
    TableSchema& env =
        s.addTable("environment_map",
                   "Lat-long HDR environment (EXR, linear Rec.709, z up, row 0 at the zenith), "
                   "importance-sampled; added to render.environment.");
    env.addPath("path", "",
                "EXR file; empty: no map. Relative paths: the working directory, "
                "then the scene file's directory.");
    env.addFloat("rotation", 0, "Turn about the vertical (+z) axis.")
        .units("deg")
        .min(-360)
        .max(360);
    env.addFloat("scale", 1, "Multiplies the map's radiance.").min(0).max(1e6);
    s.addString("embree_config", "",
                "Embree device configuration, e.g. \"isa=avx2\" to pin the BVH layout so "
                "images match across CPUs.");

    TableSchema& m = s.addTableArray("materials", "Materials, referred to by name.");
    m.addString("name", "", "Name that shapes use to refer to it.").required();
    m.addEnum("type", {"diffuse", "dielectric", "soap_film", "conductor", "plastic"}, "diffuse",
              "\"diffuse\" (Lambertian), \"dielectric\" (glass or ice, exact Fresnel; GGX when "
              "rough), \"soap_film\" (free-standing thin film: Airy reflection and "
              "straight-through transmission), \"conductor\" (metal, complex index; GGX when "
              "rough) or \"plastic\" (diffuse base under a GGX dielectric coat).");
    m.addVec3("albedo", {0.5, 0.5, 0.5}, "Diffuse reflectance per channel.").min(0).max(1);
    m.addFloat("ior", 1.31, "Dielectric index of refraction (ice 1.31).").above(0).max(10);
    m.addFloat("roughness", 0,
               "Dielectric, conductor, plastic: GGX roughness r, alpha = r^2; 0 is smooth "
               "(plastic: a near-mirror coat, alpha = 0.001).")
        .min(0)
        .max(1);
    m.addEnum("metal", {"aluminium", "copper", "gold", "silver", "custom"}, "aluminium",
              "Conductor: complex index preset at 650/550/450 nm, or \"custom\" (eta, k).");
    m.addVec3("eta", {1.5196, 0.96565, 0.53124},
              "Conductor (metal = \"custom\"): real index "
              "per channel.")
        .above(0)
        .max(100);
    m.addVec3("k", {7.6635, 6.4581, 5.0699},
              "Conductor (metal = \"custom\"): extinction "
              "coefficient per channel.")
        .min(0)
        .max(100);
    m.addFloat("coat_ior", 1.5, "Plastic: index of the coat over the diffuse base.").min(1).max(3);
    m.addEnum("film_mode", {"rgb", "spectral"}, "rgb",
              "Soap film: \"rgb\" (precomputed colour table, fast) or \"spectral\" (hero "
              "wavelengths per path, unbiased, noisier).");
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
    sp.addString("thickness_field", "",
                 "Name of a render.thickness_fields entry giving a soap film's thickness over "
                 "the sphere; empty: the material's uniform thickness.");

    TableSchema& tf = s.addTableArray(
        "thickness_fields",
        "Procedural soap-film thickness over a sphere: drainage h = top + (bottom − top)·"
        "sqrt(θ/π) (θ from `up`), wound into swirls by a divergence-free flow "
        "(docs/design/render-geometry.md). Animated by the frame time.");
    tf.addString("name", "", "Name that spheres use to refer to it.").required();
    tf.addFloat("top", 150e-9, "Thickness at the top pole.").units("m").min(0).max(1.5e-6);
    tf.addFloat("bottom", 1200e-9, "Thickness at the bottom pole.").units("m").min(0).max(1.5e-6);
    tf.addVec3("up", {0, 0, 1}, "Direction against gravity (the thin top).");
    tf.addFloat("swirl_strength", 0.25, "Arc length the flow carries the film; 0: no swirls.")
        .units("rad")
        .min(0)
        .max(10);
    tf.addFloat("swirl_scale", 2, "Eddy frequency over the sphere (larger: smaller eddies).")
        .above(0)
        .max(100);
    tf.addFloat("swirl_speed", 0.1, "How fast the flow pattern evolves; 0: frozen.")
        .units("1/s")
        .min(-100)
        .max(100);
    tf.addFloat("detail", 0.03, "Relative amplitude of fine thickness bands.").min(0).below(1);
    tf.addInt("seed", 0, "Seed of the flow's noise.").range(0, int64_t{1} << 62);

    TableSchema& me = s.addTableArray(
        "meshes",
        "Triangle meshes from files (OBJ, PLY, glTF via assimp), placed by "
        "M = translate · rotate · scale. Per-vertex film thickness (nm) from the PLY "
        "property \"thickness\" or the glTF attribute \"_THICKNESS\".");
    me.addPath("file", "",
               "Mesh file, or a per-frame sequence with a frame placeholder "
               "(film_surface.####.glb: each frame loads its own file). Relative "
               "paths: the working directory, then the scene file's directory.")
        .required();
    me.addString("material", "", "Name of a material in render.materials.").required();
    me.addVec3("emission", {0, 0, 0}, "Emitted radiance (both sides); > 0 makes an area light.")
        .units("W/(m2 sr)")
        .min(0);
    me.addVec3("translate", {0, 0, 0}, "Translation.").units("m");
    me.addVec3("rotate_axis", {0, 0, 1}, "Axis of the axis-angle rotation.");
    me.addFloat("rotate_angle", 0, "Angle of the axis-angle rotation (right-handed).")
        .units("deg")
        .min(-3600)
        .max(3600);
    me.addVec3("rotate_euler", {0, 0, 0},
               "Euler angles about the fixed x, then y, then z axes (instead of axis-angle).")
        .units("deg")
        .min(-3600)
        .max(3600);
    me.addVec3("scale", {1, 1, 1}, "Scale per axis (equal components: uniform).")
        .min(-1e6)
        .max(1e6);
    me.addBool("smooth", true, "Interpolate the file's vertex normals (if it has any).");

    TableSchema& gl =
        s.addTable("glyphs",
                   "Ellipsoid glyphs of a `rime granular` output directory (fields.csv), one per "
                   "sampled node: axes along the eigenvectors of Q + I/3, coloured through "
                   "viridis (docs/design/render-glyphs.md). Node (x, y) in d_v maps to "
                   "translate + rotate·scale·(x, y, 0).");
    gl.addPath("source", "",
               "`rime granular` output directory; empty: no glyphs. Relative "
               "paths: the working directory, then the scene file's directory.");
    gl.addEnum("color_by", {"S", "T", "nu"}, "S",
               "Field shown by colour: order parameter S, granular temperature T or volume "
               "fraction nu.");
    gl.addInt("stride", 1, "One glyph every `stride` nodes along x and y.").range(1, 4096);
    gl.addFloat("radius", 0, "Mean semi-axis r0; 0: a quarter of the glyph spacing.")
        .units("d_v")
        .min(0)
        .max(1e4);
    gl.addFloat("floor", 0.05, "Eigenvalue floor f: semi-axis a_i = r0·3(λ_i + f)/(1 + 3f).")
        .above(0)
        .max(1);
    gl.addFloat("color_min", 0,
                "Value at the colormap's start (equal to color_max: the data "
                "range).");
    gl.addFloat("color_max", 0, "Value at the colormap's end.");
    gl.addEnum("representation", {"user_geometry", "instances"}, "user_geometry",
               "Embree representation: one analytic user geometry (faster, "
               "docs/design/render-glyphs.md) or one instance of a unit sphere per glyph.");
    gl.addVec3("translate", {0, 0, 0}, "World position of the box corner (x = y = 0).").units("m");
    gl.addFloat("scale", 0.1, "World length of one d_v.").units("m").above(0).max(1e6);
    gl.addVec3("rotate_axis", {0, 0, 1}, "Axis of the axis-angle rotation.");
    gl.addFloat("rotate_angle", 0, "Angle of the axis-angle rotation (right-handed).")
        .units("deg")
        .min(-3600)
        .max(3600);
    gl.addVec3("rotate_euler", {0, 0, 0},
               "Euler angles about the fixed x, then y, then z axes (instead of axis-angle).")
        .units("deg")
        .min(-3600)
        .max(3600);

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

// The vibrated box of [Berzi2025] (`rime granular`, docs/howto/granular.md).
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
    s.addFloat("b_over_alpha", 0, "b̃/α̃ of the Landau-de Gennes bulk term (2.13).").min(0).max(1e3);
    s.addFloat("c_over_alpha", 0, "c̃/α̃ of the Landau-de Gennes bulk term (2.13).").min(0).max(1e3);
    s.addFloat("delta", 0.3, "δ, the orientational correlation length of (2.13).")
        .units("d_v")
        .above(0)
        .max(1e3);
    s.addFloat("gamma", 0.1, "γ, the anchoring length of the wall condition (2.23).")
        .units("d_v")
        .above(0)
        .max(1e3);
    s.addFloat("varphi", 0,
               "φ of (2.12) and (2.14): the orientation-enhanced diffusivity of fluctuation "
               "energy, I + φQ (the paper uses 0).")
        .min(-1)
        .max(1);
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
    s.addFloat("tolerance", 1e-10,
               "Newton stops when the max-norm residual falls below this "
               "fraction of its initial value.")
        .above(0)
        .below(1);
    s.addInt("max_iterations", 200, "Most Newton (pseudo-time) steps per solve.").range(1, 100000);
    s.addFloat("pseudo_time_step", 0.1,
               "First pseudo-time step of the continuation from the start; smaller follows "
               "the relaxation (2.2) more closely (it can select the branch).")
        .above(0)
        .max(1e12);
}

// The dendrite phase field (`rime sim`, docs/design/dendrite.md): the model of [Liu2025] on a
// flat grid. Its units are the model's own ([Kobayashi1993] style, nondimensional temperature);
// lengths are metres of the grid so that caches line up with the rest of a shot.
void declareDendrite(TableSchema& root) {
    TableSchema& s =
        root.addTable("dendrite",
                      "Ice dendrites on a flat film: phase ζ, temperature T and lattice "
                      "orientation θ_ori on a grid (`rime sim`; other commands ignore it).");
    s.addInt("j", 6, "Anisotropy mode: the number of main arms (Table 1).").range(1, 32);
    s.addFloat("M_zeta", 40, "M_ζ, phase mobility: higher grows faster and smoother.")
        .above(0)
        .max(1e9);
    s.addFloat("K", 3.7, "Latent heat: higher grows slower with more branches.").min(0).max(1e3);
    s.addFloat("a", 0.0012, "Thermal diffusivity: higher gives smoother, less branched shapes.")
        .units("m2/s")
        .min(0)
        .max(1e6);
    s.addFloat("M_ori", 10000, "M_ori, orientation mobility; 0 keeps θ_ori as prescribed.")
        .min(0)
        .max(1e12);
    s.addFloat("eps_bar", 0.01, "ε̄, interface thickness scale (Kobayashi 1993).")
        .units("m")
        .above(0)
        .max(kMaxLength);
    s.addFloat("delta", 0.04, "δ, anisotropy strength (Kobayashi 1993); 0 has no preferred arms.")
        .min(0)
        .below(1);
    s.addFloat("alpha", 0.9, "α, supercooling coefficient of ξ(T) (Kobayashi 1993).")
        .above(0)
        .below(1);
    s.addFloat("gamma", 10, "γ, thermal scaling of ξ(T) (Kobayashi 1993).").above(0).max(1e6);
    s.addFloat("T_e", 1, "T_e, melting temperature (Kobayashi 1993).").min(-1e6).max(1e6);
    s.addFloat("J", 0, "J, orientation energy weight (grain-boundary term; none in Kobayashi).")
        .min(0)
        .max(1e6);
    s.addFloat("beta", 1, "β, regularisation of |∇θ_ori| in the orientation flow.")
        .units("1/m")
        .above(0)
        .max(1e9);
    s.addFloat("noise", 0.01, "Kobayashi's noise amplitude: + noise·ζ(1−ζ)χ per substep.")
        .min(0)
        .max(1);
    s.addInt("nx", 300, "Grid cells along x.").range(3, 16384);
    s.addInt("ny", 300, "Grid cells along y.").range(3, 16384);
    s.addFloat("dx", 0.03, "Cell size; the grid is centred on the origin.")
        .units("m")
        .above(0)
        .max(kMaxLength);
    s.addFloat("time_step", 0, "Substep; 0 chooses safety × the stability limit.")
        .units("s")
        .min(0)
        .max(1e6);
    s.addFloat("safety", 0.8, "Automatic substep as a fraction of the stability limit.")
        .above(0)
        .max(1);
    s.addBool("guard", true, "Halve the substep when a field leaves its bounds (or stop).");
    s.addEnum("solver", {"grid", "particles"}, "grid",
              "Discretisation: \"grid\" (the reference, nx × ny cells of size dx) or "
              "\"particles\" (the phase-map set M: nx × ny particles at spacing dx, jittered, "
              "with the eq. (12) operators; docs/design/dendrite-particles.md). Particles write "
              "VDB points.");
    s.addFloat("particle_jitter", 0.1, "Particles: random offset per axis, in spacings.")
        .min(0)
        .max(0.45);
    s.addFloat("particle_support", 3, "Particles: kernel support radius, in spacings.")
        .min(2)
        .max(6);

    TableSchema& t = s.addTable("temperature", "Initial temperature and boundary conditions.");
    t.addFloat("initial", 0, "Initial temperature everywhere.").min(-1e6).max(1e6);
    t.addFloat("ambient", 0, "Ambient temperature of Newton cooling.").min(-1e6).max(1e6);
    t.addFloat("cooling_rate", 0, "Newton cooling: ∂T/∂t gains −rate·(T − ambient).")
        .units("1/s")
        .min(0)
        .max(1e9);
    t.addFloat("cold", 0, "Temperature of the cold sides.").min(-1e6).max(1e6);
    for (const char* side : {"x_min", "x_max", "y_min", "y_max"})
        t.addEnum(side, {"insulated", "cold"}, "insulated",
                  "This side: zero heat flux, or held at `cold` (a cold contact).");
    t.addFloat("cold_seed_width", 0, "Freeze a strip this wide along each cold side at t = 0.")
        .units("m")
        .min(0)
        .max(kMaxLength);

    TableSchema& o = s.addTable("orientation", "The prescribed lattice orientation θ_ori.");
    o.addEnum("kind", {"uniform", "spiral_log", "spiral_linear", "file"}, "uniform",
              "\"uniform\": θ0; \"spiral_log\": θ0 + rate·ln(r/dx); \"spiral_linear\": "
              "θ0 + rate·r; \"file\": the float grid `orientation` (radians) of a VDB file, "
              "voxel (i, j, 0) for cell (i, j).");
    o.addFloat("angle", 0, "θ0: the direction of the first arm.").units("deg").min(-360).max(360);
    o.addFloat("rate", 0, "Spiral rate: radians per e-fold of r, or per metre (spiral_linear).")
        .min(-1e6)
        .max(1e6);
    o.addVec3("center", {0, 0, 0}, "Spiral centre (z ignored).").units("m");
    o.addPath("file", "", "VDB file for kind = \"file\".");
    o.addFloat("noise", 0,
               "Disorder of the liquid: cells that start liquid get θ_ori + "
               "noise·(u − ½), u uniform per cell (or per noise_scale lattice node); "
               "the growing solid orders it at a rate set by M_ori·J.")
        .units("rad")
        .min(0)
        .max(100);
    o.addFloat("noise_scale", 0,
               "Correlation length of that disorder (bilinear value noise); "
               "0: independent per cell.")
        .units("m")
        .min(0)
        .max(kMaxLength);
    o.addBool("torque", false,
              "Add the anisotropy torque εε_θ|∇ζ|² of the plain gradient flow "
              "of (10) to the θ_ori equation (it turns the lattice away from "
              "every front; off in orientation-field models).");

    TableSchema& seeds = s.addTableArray("seeds", "Nucleation seeds: solid discs at t = 0.");
    seeds.addVec3("center", {0, 0, 0}, "Centre (z ignored).").units("m");
    seeds.addFloat("radius", 0.134, "Radius.").units("m").above(0).max(kMaxLength);
}

void declareFilm(TableSchema& root) {
    TableSchema& s = root.addTable(
        "film",
        "A soap film on MELP-style particles: the sparse surface set E and the dense "
        "material set L (`rime sim`; docs/design/film.md). Other commands ignore it.");
    s.addEnum("shape", {"sphere", "ellipsoid", "dome", "catenoid", "star"}, "sphere",
              "\"sphere\" and \"ellipsoid\": a floating bubble; \"dome\": a hemisphere "
              "standing on the ground plane z = center.z, its foot pinned, enclosing gas with "
              "the ground; \"catenoid\": an open film between two rings of `radius` at "
              "center.z ∓ half_height, which relaxes to a catenoid; \"star\": an open flat "
              "5-point star in the plane z = center.z spanning a star-shaped wire frame (tips "
              "at `radius`, the first along +y, notches at inner_radius), pinned on the frame "
              "(docs/design/film-star.md).");
    s.addVec3("center", {0, 0, 0}, "Centre (dome: the centre of its foot).").units("m");
    s.addFloat("radius", 0.05,
               "Sphere and dome radius; the catenoid's ring radius; the star's "
               "tip radius.")
        .units("m")
        .above(0)
        .max(kMaxLength);
    s.addVec3("semi_axes", {0.06, 0.048, 0.048}, "Ellipsoid semi-axes a, b, c.").units("m");
    s.addFloat("half_height", 0.025, "Catenoid: each ring's distance from center.z.")
        .units("m")
        .above(0)
        .max(kMaxLength);
    s.addFloat("inner_radius", 0,
               "Star: the radius of its 5 notches, below radius (0: a "
               "regular pentagram's, 0.382 radius).")
        .units("m")
        .min(0)
        .max(kMaxLength);
    s.addInt("e_count", 1200, "Surface (E) particles: geometry and the surfactant solve.")
        .range(50, 100'000'000);
    s.addInt("l_count", 20000, "Material (L) particles: volume, surfactant, momentum.")
        .range(100, 1'000'000'000);
    s.addFloat("thickness", 500e-9, "Initial film thickness η.").units("m").above(0).max(1e-4);
    s.addFloat("concentration", 1e-7, "Initial surfactant concentration Γ (MELP's soap load).")
        .units("mol/m2")
        .above(0)
        .max(1e-3);
    s.addFloat("surface_tension", 0.07275,
               "γ0 of the equation of state γ = γ0 − s R̄ T Γ (pure water at 20 °C).")
        .units("N/m")
        .above(0)
        .max(1);
    s.addFloat("marangoni_scale", 180,
               "s, the Marangoni amplification: 180 makes s R̄ Γ0 pure water's "
               "|dγ/dT| = 1.5e-4 N/(m K) (MELP uses 1000).")
        .min(0)
        .max(1e6);
    s.addFloat("air_drag", 0.033,
               "Linear air drag per area on the velocity relative to the "
               "wind (Stokes boundary layer).")
        .units("kg/(m2 s)")
        .min(0)
        .max(1e6);
    s.addVec3("wind", {0, 0, 0}, "Wind velocity.").units("m/s");
    s.addVec3("gravity", {0, 0, -9.81}, "Gravity (drainage acts tangentially).").units("m/s2");
    s.addFloat("ambient_temperature", 298.15, "Ambient temperature at center.")
        .units("K")
        .above(0)
        .max(1e4);
    s.addVec3("temperature_gradient", {0, 0, 0},
              "Gradient of the ambient temperature the film relaxes to (a warm base: "
              "negative z).")
        .units("K/m");
    s.addBool("temperature_follows_film", true,
              "A free bubble carries its ambient temperature field: the gradient stays across "
              "the bubble as it sinks under its film's weight or drifts in the wind. Films held "
              "by a wire keep the field fixed in space.");
    s.addFloat("lagrangian_spreading", 5e-5,
               "Diffusivity of L's shift toward uniform coverage, which keeps L from bunching "
               "where the flow converges and leaving holes beside it (0: off).")
        .units("m2/s")
        .min(0)
        .max(1);
    s.addEnum("capillary_step", {"implicit", "explicit"}, "implicit",
              "The capillary force: \"implicit\" in the normal displacement (no capillary "
              "stability limit; substeps from capillary_wavelength), or \"explicit\" (bound by "
              "the fastest wave the E spacing resolves).");
    s.addFloat("capillary_wavelength", 0.05,
               "Implicit step: capillary waves this long and longer get 8 substeps a period "
               "(5 cm: the l = 6 mode of a 5 cm bubble). Shorter: more substeps, finer wobble.")
        .units("m")
        .above(0)
        .max(kMaxLength);
    s.addFloat("time_step", 0, "Force this substep (0: from the stability limits).")
        .units("s")
        .min(0)
        .max(1);
    s.addBool("guard", true,
              "Stability guard: halve the substep on non-finite or exploding "
              "values, stop with a message naming the particle.");
    s.addFloat("mesh_edge", 0.004, "Edge length of the renderable film surface's mesh.")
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
    declareCamera(root);
    declareRender(root);
    declareGranular(root);
    declareDendrite(root);
    declareFilm(root);
    root.checkDefaults();
    return root;
}

}  // namespace

const TableSchema& rimeSchema() {
    static const TableSchema schema = buildRimeSchema();
    return schema;
}

}  // namespace rime::scene
