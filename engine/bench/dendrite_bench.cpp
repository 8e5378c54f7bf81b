// Dendrite grid solver throughput: cell updates per second (one update = one substep of ζ,
// T and, where it evolves, θ_ori in one cell) against grid size, per device. A growing
// Kobayashi seed with noise, so the anisotropy is evaluated on a real front.
#include <benchmark/benchmark.h>

#include "dendrite_bench_setup.h"

namespace {

using rime::core::Device;
using namespace rime::dendrite;

void BM_DendriteGrid(benchmark::State& state, Device d, bool orientation) {
    if (rime::bench::skipUnavailable(state, d)) return;
    const int cells = static_cast<int>(state.range(0));
    GridSolver solver(d, rime::bench::dendriteBenchSetup(cells, orientation));
    rime::bench::timeDendriteSubsteps(state, d, solver);
    state.SetItemsProcessed(state.iterations() * rime::bench::kDendriteSubsteps *
                            static_cast<int64_t>(cells) * cells);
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
