// Shared by the engine's benchmark suites: skipping devices this machine
// lacks, and timing from a synchronised device to a synchronised device
// (so a CUDA row includes launch and completion, not just the enqueue).
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>

#include "core/device.h"
#include "core/memory.h"

namespace rime::bench {

inline bool skipUnavailable(benchmark::State& state, core::Device d) {
    if (d == core::Device::Cuda && core::cudaDeviceCount() == 0) {
        state.SkipWithError(core::cudaCompiled() ? "no GPU" : "built without CUDA");
        return true;
    }
    return false;
}

// Times body() per iteration after prepare() (untimed). Register with
// UseManualTime().
template <typename Prepare, typename Body>
void timeIterations(benchmark::State& state, core::Device d, Prepare&& prepare, Body&& body) {
    for (auto _ : state) {
        prepare();
        core::deviceSynchronize(d);
        const auto t0 = std::chrono::steady_clock::now();
        body();
        core::deviceSynchronize(d);
        const auto t1 = std::chrono::steady_clock::now();
        state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    }
}

inline void noPrepare() {}

}  // namespace rime::bench
