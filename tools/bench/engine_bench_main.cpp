// rime-engine-bench: the engine's Google Benchmark suites on their own, for
// machines that have only the engine (the GPU machine; tools/gpu-check.sh).
// `rime bench` runs the same suites from the full CLI.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "core/device.h"

int main(int argc, char** argv) {
    benchmark::AddCustomContext("rime.cpu", rime::core::describeDevice(rime::core::Device::Cpu));
    if (rime::core::cudaDeviceCount() > 0)
        benchmark::AddCustomContext("rime.cuda",
                                    rime::core::describeDevice(rime::core::Device::Cuda));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
