// Dendrite grid solver throughput: cell updates per second (one update = one substep of ζ,
// T and, where it evolves, θ_ori in one cell) against grid size, per device. A growing
// Kobayashi seed with noise, so the anisotropy is evaluated on a real front.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_timing.h"
#include "core/device.h"
#include "dendrite/grid_solver.h"

namespace {

using rime::core::Device;
using namespace rime::dendrite;

GridSetup benchSetup(int cells, bool orientation) {
    GridSetup s;
    s.nx = s.ny = cells;
    s.dx = 0.03;
    s.physics.mZeta = 1.0 / 3e-4;
    s.physics.K = 1.6;
    s.physics.a = 1.0;
    s.physics.noise = 0.01;
    s.physics.mOri = orientation ? 50.0 : 0.0;
    s.physics.J = orientation ? 1e-4 : 0.0;
    s.seeds = {Seed{0.0, 0.0, 0.05 * cells * s.dx}};
    s.guardInterval = 16;
    return s;
}

void BM_DendriteGrid(benchmark::State& state, Device d, bool orientation) {
    if (rime::bench::skipUnavailable(state, d)) return;
    const int cells = static_cast<int>(state.range(0));
    constexpr int kSubsteps = 16;
    GridSolver solver(d, benchSetup(cells, orientation));
    solver.advanceTo(solver.stepInForce() * kSubsteps);  // warm-up, first allocations
    rime::bench::timeIterations(state, d, rime::bench::noPrepare, [&] {
        const uint64_t before = solver.substeps();
        solver.advanceTo(solver.time() + solver.stepInForce() * kSubsteps * 0.999999);
        benchmark::DoNotOptimize(solver.substeps() - before);
    });
    state.SetItemsProcessed(state.iterations() * kSubsteps * static_cast<int64_t>(cells) * cells);
    state.counters["cells"] = static_cast<double>(cells) * cells;
}

void cpuSizes(benchmark::internal::Benchmark* b) {
    b->ArgName("n")->Arg(128)->Arg(256)->Arg(512)->Arg(1024)->UseManualTime()->Unit(
        benchmark::kMillisecond);
}

void cudaSizes(benchmark::internal::Benchmark* b) {
    b->ArgName("n")->Arg(256)->Arg(1024)->Arg(2048)->Arg(4096)->UseManualTime()->Unit(
        benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_DendriteGrid, cpu, Device::Cpu, false)->Apply(cpuSizes);
BENCHMARK_CAPTURE(BM_DendriteGrid, cuda, Device::Cuda, false)->Apply(cudaSizes);
BENCHMARK_CAPTURE(BM_DendriteGrid, cpu_orientation, Device::Cpu, true)->Apply(cpuSizes);
BENCHMARK_CAPTURE(BM_DendriteGrid, cuda_orientation, Device::Cuda, true)->Apply(cudaSizes);

}  // namespace
