// Dendrite particle solver throughput: particle updates per second (one update = one substep
// of ζ, T and, where it evolves, θ_ori at one particle of the phase-map set M) against the
// particle count, per device. The Kobayashi seed of the grid benchmark on a jittered lattice
// with a ~28-neighbour kernel (support 3 × spacing), so its rows compare with
// BM_DendriteGrid's cell updates/s at the same n.
#include <benchmark/benchmark.h>

#include "bench_timing.h"
#include "core/device.h"
#include "dendrite/particle_solver.h"

namespace {

using rime::core::Device;
using namespace rime::dendrite;

ParticleSetup benchSetup(int side, bool orientation) {
    ParticleSetup s;
    s.nx = s.ny = side;
    s.spacing = 0.03;
    s.physics.mZeta = 1.0 / 3e-4;
    s.physics.K = 1.6;
    s.physics.a = 1.0;
    s.physics.noise = 0.01;
    s.physics.mOri = orientation ? 50.0 : 0.0;
    s.physics.J = orientation ? 1e-4 : 0.0;
    s.randomFrames = orientation;  // the frame rotations are part of the orientation cost
    s.seeds = {Seed{0.0, 0.0, 0.05 * side * s.spacing}};
    return s;
}

void BM_DendriteParticles(benchmark::State& state, Device d, bool orientation) {
    if (rime::bench::skipUnavailable(state, d)) return;
    const int side = static_cast<int>(state.range(0));
    constexpr int kSubsteps = 16;
    ParticleSolver solver(d, benchSetup(side, orientation));
    solver.advanceTo(solver.stepInForce() * kSubsteps);  // warm-up
    rime::bench::timeIterations(state, d, rime::bench::noPrepare, [&] {
        const uint64_t before = solver.substeps();
        solver.advanceTo(solver.time() + solver.stepInForce() * kSubsteps * 0.999999);
        benchmark::DoNotOptimize(solver.substeps() - before);
    });
    state.SetItemsProcessed(state.iterations() * kSubsteps * solver.size());
    state.counters["particles"] = static_cast<double>(solver.size());
    state.counters["pairs/particle"] =
        static_cast<double>(solver.pairCount()) / static_cast<double>(solver.size());
}

void cpuSizes(benchmark::internal::Benchmark* b) {
    b->ArgName("n")->Arg(64)->Arg(128)->Arg(256)->Arg(512)->UseManualTime()->Unit(
        benchmark::kMillisecond);
}

void cudaSizes(benchmark::internal::Benchmark* b) {
    b->ArgName("n")->Arg(256)->Arg(1024)->Arg(2048)->UseManualTime()->Unit(
        benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_DendriteParticles, cpu, Device::Cpu, false)->Apply(cpuSizes);
BENCHMARK_CAPTURE(BM_DendriteParticles, cuda, Device::Cuda, false)->Apply(cudaSizes);
BENCHMARK_CAPTURE(BM_DendriteParticles, cpu_orientation, Device::Cpu, true)->Apply(cpuSizes);
BENCHMARK_CAPTURE(BM_DendriteParticles, cuda_orientation, Device::Cuda, true)->Apply(cudaSizes);

}  // namespace
