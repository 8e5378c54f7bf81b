// Ten-second runs of the shipped film scenes at their full size (1 200 E, 20 000 L), on each
// device: the drifts, L's thickness range and the guard's reductions a TD asks for over a shot
// (docs/results/film.md, *Ten-second runs*). RIME_STUDY_SECONDS shortens them; RIME_STUDY_SCENE
// picks one (0-4, kScenes' order).
#include <gtest/gtest.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "film/film_solver_fixtures.h"
#include "support/devices.h"

namespace {

using namespace film_solver_fixtures;

// The area-weighted height of E.
double centroidZ(const FilmSolver& f) {
    const auto P = f.eulerian().buffer<Attr::Position>().toHost();
    const auto A = f.eulerian().buffer<Attr::Area>().toHost();
    double z = 0, a = 0;
    for (size_t i = 0; i < P.size(); ++i) z += A[i] * P[i].z, a += A[i];
    return z / a;
}

class FilmLongRunStudy : public ::testing::TestWithParam<Device> {};

TEST_P(FilmLongRunStudy, TenSecondsOnEveryScene) {
    const Device dev = GetParam();
    RIME_REQUIRE_DEVICE(dev);
    const char* sv = std::getenv("RIME_STUDY_SECONDS");
    const double seconds = sv ? std::atof(sv) : 10.0;
    const char* one = std::getenv("RIME_STUDY_SCENE");
    for (int k = 0; k < 5; ++k) {
        if (one && std::atoi(one) != k) continue;
        FilmSetup s = sceneSetup(kScenes[k]);
        s.eCount = 1200;
        s.lCount = 20000;
        const auto t0 = std::chrono::steady_clock::now();
        FilmSolver f(dev, s);
        const FilmDiagnostics d0 = f.diagnostics();
        double lo = d0.minThickness, hi = d0.maxThickness;
        std::printf("  %s:\n", sceneName(kScenes[k]));
        const int frames = int(std::lround(seconds * 30));
        int frame = 0;
        try {
            for (frame = 1; frame <= frames; ++frame) {
                f.advanceTo(frame / 30.0);
                const FilmDiagnostics d = f.diagnostics();
                lo = std::min(lo, d.minThickness);
                hi = std::max(hi, d.maxThickness);
                if (frame % 30 == 0 || frame == frames || std::getenv("RIME_STUDY_EVERY_FRAME"))
                    std::printf(
                        "    t %5.2f s: %6.2f substeps/frame, %d guard reductions, centroid z "
                        "%+.4f m, volume drift %+.2e, surfactant drift %+.2e, L thickness "
                        "%.0f-%.0f nm\n",
                        f.time(), double(f.steps()) / frame, f.guardReductions(), centroidZ(f),
                        d.liquidVolume / d0.liquidVolume - 1,
                        d.surfactantAmount / d0.surfactantAmount - 1, d.minThickness * 1e9,
                        d.maxThickness * 1e9);
                std::fflush(stdout);
            }
        } catch (const rime::Error& e) {
            std::printf("    stopped at frame %d: %s\n", frame, e.what());
        }
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("    %d of %d frames, %.0f s wall, L thickness over the run %.0f-%.0f nm\n",
                    std::min(frame, frames + 1) - 1, frames, wall, lo * 1e9, hi * 1e9);
    }
}

RIME_INSTANTIATE_DEVICES(FilmLongRunStudy);

}  // namespace
