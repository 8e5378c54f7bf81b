// The l = 2 wobble against the model's analytic frequency and decay, and its convergence in the
// substep (docs/design/film.md, *The l = 2 wobble*; docs/results/film.md).
#include <gtest/gtest.h>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "film/wobble_fixtures.h"

namespace {

using namespace wobble_fixtures;

double envOr(const char* name, double fallback) {
    const char* v = std::getenv(name);
    return v ? std::atof(v) : fallback;
}

struct WobbleRun {
    std::vector<double> t, a;
    DampedCosine fit;
    double substepsPerFrame = 0, seconds = 0;
};

WobbleRun runWobble(FilmSetup s, double seconds, double sampleRate) {
    WobbleRun r;
    FilmSolver f(Device::Cpu, s);
    const int samples = int(std::lround(seconds * sampleRate));
    r.t.push_back(0);
    r.a.push_back(signedAspectX(f));
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 1; k <= samples; ++k) {
        f.advanceTo(k / sampleRate);
        r.t.push_back(f.time());
        r.a.push_back(signedAspectX(f));
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.substepsPerFrame = double(f.steps()) / (seconds * 30.0);
    const WobbleModel m = analyticWobble(s, std::cbrt(0.055 * 0.05 * 0.05));
    r.fit = fitDampedCosine(r.t, r.a, m.omega);
    return r;
}

// The wobbling bubble at several capillaryStepsPerPeriod N: the fitted frequency and decay
// against the model's, and the aspect history's deviation from the finest run.
// RIME_WOBBLE_N (a comma list), RIME_WOBBLE_SECONDS, RIME_WOBBLE_E / _L change the runs.
TEST(FilmWobbleStudy, FrequencyAndDecayAgainstTheSubstep) {
    const double seconds = envOr("RIME_WOBBLE_SECONDS", 1.0);
    const double rate = envOr("RIME_WOBBLE_RATE", 60.0);
    std::vector<double> ns;
    {
        const char* v = std::getenv("RIME_WOBBLE_N");
        std::string list = v ? v : "32,16,8,4";
        size_t pos = 0;
        while (pos < list.size()) {
            const size_t comma = list.find(',', pos);
            ns.push_back(std::atof(list.substr(pos, comma - pos).c_str()));
            if (comma == std::string::npos) break;
            pos = comma + 1;
        }
    }
    FilmSetup base = wobblingBubble();
    base.eCount = int64_t(envOr("RIME_WOBBLE_E", double(base.eCount)));
    base.lCount = int64_t(envOr("RIME_WOBBLE_L", double(base.lCount)));
    base.params.normalSmoothing = envOr("RIME_WOBBLE_XSPH_N", base.params.normalSmoothing);
    base.params.tangentialSmoothing = envOr("RIME_WOBBLE_XSPH_T", base.params.tangentialSmoothing);
    base.params.airDrag = envOr("RIME_WOBBLE_DRAG", base.params.airDrag);
    base.params.capillaryImplicitWeight =
        envOr("RIME_WOBBLE_BETA", base.params.capillaryImplicitWeight);
    base.params.marangoniScale = envOr("RIME_WOBBLE_S", base.params.marangoniScale);
    base.params.surfaceTension0 = envOr("RIME_WOBBLE_GAMMA0", base.params.surfaceTension0);
    const WobbleModel m = analyticWobble(base, std::cbrt(0.055 * 0.05 * 0.05));
    std::printf("  model: omega0 %.3f rad/s, decay %.4f 1/s, omega %.3f rad/s (gamma %.5f N/m)\n",
                m.omega0, m.decay, m.omega, m.tension);
    std::vector<WobbleRun> runs;
    for (const double n : ns) {
        FilmSetup s = base;
        s.params.capillaryStepsPerPeriod = n;
        runs.push_back(runWobble(s, seconds, rate));
        const WobbleRun& r = runs.back();
        double worst = 0;
        for (size_t k = 0; k < r.a.size(); ++k)
            worst = std::max(worst, std::abs(r.a[k] - runs.front().a[k]));
        const double period = 2 * std::numbers::pi / r.fit.omega;
        std::printf(
            "  N %5.1f: %5.2f substeps/frame, %.1f s: omega %.3f (%+.2f %%), decay %.4f (%+.1f %%; "
            "%.2f %% a period beyond the model), amplitude %.4f, offset %+.5f, rms %.2e, worst "
            "deviation from N %.0f: %.3f of %.4f\n",
            n, r.substepsPerFrame, r.seconds, r.fit.omega, 100 * (r.fit.omega / m.omega - 1),
            r.fit.decay, 100 * (r.fit.decay / m.decay - 1),
            100 * (1 - std::exp(-(r.fit.decay - m.decay) * period)), r.fit.amplitude,
            r.fit.offset, r.fit.rms, ns.front(), worst / std::abs(r.a[0]), r.a[0]);
        if (std::getenv("RIME_WOBBLE_PRINT")) {
            std::printf("    a:");
            for (const double a : r.a) std::printf(" %+.5f", a);
            std::printf("\n");
        }
        std::fflush(stdout);
    }
}

}  // namespace
