// `rime sim` for [film]: scene keys → FilmSetup, the solver, the render surface, per-frame
// caches and checkpoints, --resume.
#include "film_sim.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/frames.h"
#include "core/interrupt.h"
#include "core/log.h"
#include "core/progress.h"
#include "exit_codes.h"
#include "film/film_solver.h"
#include "film/film_surface.h"
#include "film/shapes.h"
#include "io/film_cache.h"
#include "rime/version.h"
#include "scene_loading.h"

namespace fs = std::filesystem;

namespace rime::cli {

namespace {

core::Vec3f toFloat(const core::Vec3d& v) {
    return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

// A regular pentagram's notch / tip radius: cos 72 / cos 36 = (3 - sqrt 5) / 2.
constexpr double kPentagramInnerRatio = 0.3819660112501051;

film::FilmSetup filmSetupFromScene(const scene::Scene& sc) {
    film::FilmSetup s;
    const std::string shape = sc.getString("film.shape");
    // The solver samples in single precision: the shape holds the values it reads.
    const core::Vec3f center = toFloat(sc.getVec3("film.center"));
    const float radius = static_cast<float>(sc.getFloat("film.radius"));
    const core::Vec3f semiAxes = toFloat(sc.getVec3("film.semi_axes"));
    const float halfHeight = static_cast<float>(sc.getFloat("film.half_height"));
    const core::Vec3d c{center.x, center.y, center.z};
    if (shape == "ellipsoid") {
        if (!(semiAxes.x > 0 && semiAxes.y > 0 && semiAxes.z > 0))
            throw InputError(sceneValueError(sc, "film.semi_axes", "semi-axes must be positive"));
        s.shape = film::FilmShape::ellipsoid({semiAxes.x, semiAxes.y, semiAxes.z}, c);
    } else if (shape == "dome") {
        s.shape = film::FilmShape::dome(radius, radius, c);
    } else if (shape == "catenoid") {
        s.closed = false;
        // A catenoid spans two rings only up to separation 1.3255 R (film/shapes.h).
        if (2.0 * halfHeight > 1.3255 * radius)
            throw InputError(sceneValueError(
                sc, "film.half_height",
                "the rings are too far apart for a film to span them: 2 half_height must be "
                "at most 1.3255 radius (" +
                    std::to_string(0.66275 * radius) + " m)"));
        s.shape = film::FilmShape::catenoid(radius, 2.0 * halfHeight, c);
    } else if (shape == "star") {
        s.closed = false;
        // 0: a regular pentagram's notches (on the lines joining the tips), 0.382 radius.
        const double inner = sc.getFloat("film.inner_radius");
        const float innerRadius =
            static_cast<float>(inner > 0 ? inner : kPentagramInnerRatio * radius);
        if (!(innerRadius < radius))
            throw InputError(
                sceneValueError(sc, "film.inner_radius",
                                "the star's notches must lie inside its tips: inner_radius "
                                "must be below radius (" +
                                    std::to_string(radius) + " m)"));
        s.shape = film::FilmShape::star(radius, innerRadius, c);
    } else {
        s.shape = film::FilmShape::sphere(radius, c);
    }
    s.eCount = sc.getInt("film.e_count");
    s.lCount = sc.getInt("film.l_count");
    s.thickness = sc.getFloat("film.thickness");
    s.concentration = sc.getFloat("film.concentration");
    s.timeStep = sc.getFloat("film.time_step");
    s.guard = sc.getBool("film.guard");
    film::FilmParams& p = s.params;
    p.surfaceTension0 = sc.getFloat("film.surface_tension");
    p.marangoniScale = sc.getFloat("film.marangoni_scale");
    p.airDrag = sc.getFloat("film.air_drag");
    p.wind = toFloat(sc.getVec3("film.wind"));
    p.gravity = toFloat(sc.getVec3("film.gravity"));
    p.ambientTemperature = sc.getFloat("film.ambient_temperature");
    p.temperatureGradient = toFloat(sc.getVec3("film.temperature_gradient"));
    p.referencePoint = center;
    p.temperatureFollowsFilm = sc.getBool("film.temperature_follows_film");
    p.lagrangianSpreading = sc.getFloat("film.lagrangian_spreading");
    p.capillaryImplicit = sc.getString("film.capillary_step") == "implicit";
    p.capillaryWavelength = sc.getFloat("film.capillary_wavelength");
    return s;
}

std::string checkpointPath(const std::string& dir, int frame) {
    return core::FramePattern(dir + "/film.####.ckpt").path(frame);
}

// Solver checkpoint, then the surface's: [u64 size][solver][u64 size][surface].
void writeCheckpoint(const std::string& path, const film::FilmSolver& solver,
                     const film::FilmSurface& surface) {
    const std::vector<std::byte> a = solver.checkpoint(), b = surface.serialize();
    std::string out;
    auto put = [&](const std::vector<std::byte>& v) {
        const uint64_t n = v.size();
        out.append(reinterpret_cast<const char*>(&n), sizeof n);
        out.append(reinterpret_cast<const char*>(v.data()), v.size());
    };
    put(a);
    put(b);
    core::writeFileAtomically(path, out);
}

void readCheckpoint(const std::string& path, film::FilmSolver& solver, film::FilmSurface& surface) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot read the checkpoint");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto* p = reinterpret_cast<const std::byte*>(bytes.data());
    const std::byte* end = p + bytes.size();
    auto take = [&]() -> std::pair<const std::byte*, std::size_t> {
        uint64_t n = 0;
        if (end - p < static_cast<std::ptrdiff_t>(sizeof n))
            throw InputError(path + ": truncated checkpoint");
        std::memcpy(&n, p, sizeof n);
        p += sizeof n;
        if (static_cast<uint64_t>(end - p) < n) throw InputError(path + ": truncated checkpoint");
        const std::byte* at = p;
        p += n;
        return {at, static_cast<std::size_t>(n)};
    };
    try {
        const auto a = take();
        solver.loadCheckpoint(a.first, a.second);
        const auto b = take();
        surface = film::FilmSurface::deserialize(solver.device(), b.first, b.second);
    } catch (const InputError& e) {
        throw InputError(path + ": " + e.what());
    }
}

}  // namespace

int runFilmSim(const scene::Scene& sc, const std::string& scenePath, const std::string& output,
               core::Device device, const std::vector<int>& frames, double frameRate, bool resume) {
    const film::FilmSetup setup = filmSetupFromScene(sc);
    film::FilmSolver solver(device, setup);
    const double edge = sc.getFloat("film.mesh_edge");
    // The render surface starts on the film's shape: a catenoid's cylinder relaxes onto the
    // catenoid the mesh starts on, and the projection covers the gap.
    film::FilmSurface surface(film::meshShape(setup.shape, edge), device);
    std::error_code ec;
    fs::create_directories(output, ec);
    if (ec) throw IoError(output + ": cannot create the output directory: " + ec.message());

    size_t first = 0;
    if (resume) {
        // The last frame whose caches and checkpoint are all there.
        for (size_t k = frames.size(); k-- > 0;) {
            if (io::filmFrameComplete(output, frames[k]) &&
                fs::exists(checkpointPath(output, frames[k]))) {
                readCheckpoint(checkpointPath(output, frames[k]), solver, surface);
                first = k + 1;
                core::logInfo("sim: resuming after frame ", frames[k], " (t = ", solver.time(),
                              " s, ", solver.steps(), " substeps)");
                break;
            }
        }
        if (first == 0) core::logInfo("sim: --resume found no complete frame; starting at 0");
        if (first == frames.size()) {
            core::logInfo("sim: every frame is complete in ", output);
            return kExitOk;
        }
    }
    core::logInfo("sim: film ", sc.getString("film.shape"), ", ", solver.eulerian().size(),
                  " E and ", solver.lagrangian().size(), " L particles, ", frames.size() - first,
                  " frames on ", core::describeDevice(device), ", render mesh ",
                  surface.vertexCount(), " vertices");
    io::MetaMap meta;
    meta["rime_revision"] = std::string(kGitRevision);
    meta["rime_scene"] = scenePath;
    meta["rime_scene_name"] = sc.getString("scene.name");
    meta["rime_seed"] = sc.getInt("scene.seed");
    meta["rime_device"] = std::string(core::deviceName(device));
    meta["film_shape"] = sc.getString("film.shape");
    core::Interrupter interrupter;
    core::ProgressReporter progress("sim", static_cast<int64_t>(frames.size() - first), "frames");
    const auto start = std::chrono::steady_clock::now();
    const uint64_t stepsBefore = solver.steps();
    for (size_t k = first; k < frames.size(); ++k) {
        const int frame = frames[k];
        const double time = frame / frameRate;
        if (time < solver.time())
            throw InputError(sceneValueError(
                sc, "scene.frames",
                "frame " + std::to_string(frame) + " lies before the resumed state"));
        solver.advanceTo(time, &interrupter);
        surface.update(solver.eulerian(), solver.lagrangian());
        io::FilmFrame f;
        f.frame = frame;
        f.time = time;
        f.L = &solver.lagrangian();
        f.E = &solver.eulerian();
        f.surface = &surface;
        f.metadata = meta;
        f.metadata["film_substeps"] = static_cast<int64_t>(solver.steps());
        interrupter.poll();
        io::writeFilmFrame(output, f);
        // The checkpoint last: a frame counts as complete for --resume only with it.
        writeCheckpoint(checkpointPath(output, frame), solver, surface);
        const film::FilmDiagnostics d = solver.diagnostics();
        core::logVerbose("frame ", frame, " (t = ", time, " s, ", solver.steps(),
                         " substeps, ", solver.guardReductions(), " guard reductions): liquid ",
                         d.liquidVolume, " m^3, surfactant ", d.surfactantAmount,
                         " mol, thickness ", d.minThickness, " to ", d.maxThickness,
                         " m, gas excess ", d.gasExcessPressure, " Pa, max speed ", d.peakSpeed,
                         " m/s");
        progress.update();
    }
    progress.finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    core::logInfo("sim: ", solver.steps() - stepsBefore, " substeps in ", seconds, " s (",
                  seconds / static_cast<double>(frames.size() - first), " s per frame), ",
                  solver.guardReductions(), " guard reductions; wrote ", output,
                  "/film_{L,E}.####.vdb, film_surface.####.glb");
    return kExitOk;
}

}  // namespace rime::cli
