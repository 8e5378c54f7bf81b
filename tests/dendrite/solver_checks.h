// Checks both dendrite solvers must pass, written once: the CPU result is bit-identical for 1
// and 2 threads, and CUDA agrees with the CPU to a bound. Solver is GridSolver or
// ParticleSolver; its fields() has zeta, T and orientation.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/device.h"
#include "core/parallel.h"

namespace rime::dendrite::checks {

class ThreadCountScope {
public:
    explicit ThreadCountScope(int threads) : mSaved(core::threadCount()) {
        core::setThreadCount(threads);
    }
    ~ThreadCountScope() { core::setThreadCount(mSaved); }

private:
    int mSaved;
};

inline bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <typename Solver, typename Setup>
void expectBitIdenticalForOneAndTwoThreads(const Setup& setup, double time) {
    auto runWith = [&](int threads) {
        ThreadCountScope scope(threads);
        Solver solver(core::Device::Cpu, setup);
        solver.advanceTo(time);
        return solver.fields();
    };
    const auto one = runWith(1), two = runWith(2);
    EXPECT_TRUE(sameBits(one.zeta, two.zeta));
    EXPECT_TRUE(sameBits(one.T, two.T));
    EXPECT_TRUE(sameBits(one.orientation, two.orientation));
}

template <typename Solver, typename Setup>
void expectCudaAgreesWithCpu(const Setup& setup, double time, double bound) {
    Solver cpu(core::Device::Cpu, setup), gpu(core::Device::Cuda, setup);
    cpu.advanceTo(time);
    gpu.advanceTo(time);
    ASSERT_EQ(cpu.substeps(), gpu.substeps());
    const auto a = cpu.fields(), b = gpu.fields();
    double dz = 0, dT = 0, dO = 0;
    for (size_t k = 0; k < a.zeta.size(); ++k) {
        dz = std::max(dz, std::abs(a.zeta[k] - b.zeta[k]));
        dT = std::max(dT, std::abs(a.T[k] - b.T[k]));
        dO = std::max(dO, std::abs(a.orientation[k] - b.orientation[k]));
    }
    std::printf("  max |diff|: zeta %.3g, T %.3g, orientation %.3g\n", dz, dT, dO);
    EXPECT_LT(dz, bound);
    EXPECT_LT(dT, bound);
    EXPECT_LT(dO, bound);
}

}  // namespace rime::dendrite::checks
