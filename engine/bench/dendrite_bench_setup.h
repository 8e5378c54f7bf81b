// What the grid and particle dendrite benchmarks share: the scene (a growing Kobayashi seed
// with noise, so the anisotropy is evaluated on a real front; the orientation rows add the
// θ_ori flow) and the timed unit (16 substeps, including the guard's check and checkpoint).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdint>

#include "bench_timing.h"
#include "core/device.h"
#include "dendrite/grid_solver.h"

namespace rime::bench {

inline dendrite::GridSetup dendriteBenchSetup(int cells, bool orientation) {
    dendrite::GridSetup s;
    s.nx = s.ny = cells;
    s.dx = 0.03;
    s.physics.mZeta = 1.0 / 3e-4;
    s.physics.K = 1.6;
    s.physics.a = 1.0;
    s.physics.noise = 0.01;
    s.physics.mOri = orientation ? 50.0 : 0.0;
    s.physics.J = orientation ? 1e-4 : 0.0;
    s.seeds = {dendrite::Seed{0.0, 0.0, 0.05 * cells * s.dx}};
    s.guardInterval = 16;
    return s;
}

constexpr int kDendriteSubsteps = 16;

// Times kDendriteSubsteps substeps per iteration after a warm-up of as many (first allocations).
template <typename Solver>
void timeDendriteSubsteps(benchmark::State& state, core::Device d, Solver& solver) {
    solver.advanceTo(solver.stepInForce() * kDendriteSubsteps);
    timeIterations(state, d, noPrepare, [&] {
        const uint64_t before = solver.substeps();
        solver.advanceTo(solver.time() + solver.stepInForce() * kDendriteSubsteps * 0.999999);
        benchmark::DoNotOptimize(solver.substeps() - before);
    });
}

}  // namespace rime::bench
