// Ten-second runs of the shipped film scenes at reduced size (300 E, 5 000 L: a quarter of the
// scenes' counts at their E:L ratio): 300 frames with no guard failure, the liquid and the
// surfactant conserved to the bit, L's thickness inside the guard's bounds with room, and the
// guard's reductions few. The full-size runs are tools/film_long_run.py's
// (docs/results/film.md, *Ten-second runs*).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "film/film_solver_fixtures.h"
#include "support/devices.h"

namespace {

using namespace film_solver_fixtures;

class FilmLongRunTest : public ::testing::TestWithParam<Device> {};

TEST_P(FilmLongRunTest, EveryHeldAndFreeSceneRunsTenSeconds) {
    RIME_REQUIRE_DEVICE(GetParam());
    const auto devices = rime::core::compiledDevices();
    if (GetParam() == Device::Cpu &&
        std::find(devices.begin(), devices.end(), Device::Cuda) != devices.end())
        GTEST_SKIP() << "minutes of CPU work: the CPU build runs it, a CUDA build its CUDA instance";
    // The star is not here: under its wind load L thins steadily (101 nm by 3 s at full size),
    // and a ten-second run of it is not yet shown to hold (docs/results/film.md).
    for (const Scene k : {Scene::Sphere, Scene::Ellipsoid, Scene::Dome, Scene::Catenoid}) {
        FilmSetup s = sceneSetup(k);
        s.eCount = 300;
        s.lCount = 5000;
        FilmSolver f(GetParam(), s);
        const FilmDiagnostics d0 = f.diagnostics();
        double lo = d0.minThickness, hi = d0.maxThickness;
        int frame = 1;
        try {
            for (; frame <= 300; ++frame) {
                f.advanceTo(frame / 30.0);
                if (frame % 10 == 0) {
                    const FilmDiagnostics d = f.diagnostics();
                    lo = std::min(lo, d.minThickness);
                    hi = std::max(hi, d.maxThickness);
                }
                if (frame % 60 == 0) {
                    std::printf("    %s: t = %.0f s, %llu substeps\n", sceneName(k), f.time(),
                                static_cast<unsigned long long>(f.steps()));
                    std::fflush(stdout);
                }
            }
        } catch (const rime::Error& e) {
            ADD_FAILURE() << sceneName(k) << ": stopped at frame " << frame << ": " << e.what();
            continue;
        }
        const FilmDiagnostics d = f.diagnostics();
        std::fflush(stdout);
        std::printf(
            "  %s: %.2f substeps/frame, %d guard reductions, L thickness %.0f-%.0f nm, volume "
            "drift %+.1e, surfactant drift %+.1e\n",
            sceneName(k), f.steps() / 300.0, f.guardReductions(), lo * 1e9, hi * 1e9,
            d.liquidVolume / d0.liquidVolume - 1, d.surfactantAmount / d0.surfactantAmount - 1);
        EXPECT_NEAR(f.time(), 10.0, 1e-9) << sceneName(k);
        EXPECT_NEAR(d.liquidVolume / d0.liquidVolume, 1.0, 1e-10) << sceneName(k);
        EXPECT_NEAR(d.surfactantAmount / d0.surfactantAmount, 1.0, 1e-10) << sceneName(k);
        // Room inside the guard's [20 nm, 8 um]: a run that only just survives fails here.
        EXPECT_GT(lo, 2.0 * s.params.minThickness) << sceneName(k);
        EXPECT_LT(hi, 0.5 * s.params.maxThickness) << sceneName(k);
        EXPECT_LE(f.guardReductions(), 10) << sceneName(k);
    }
}

RIME_INSTANTIATE_DEVICES(FilmLongRunTest);

}  // namespace
