// Compiled by nvcc in CUDA builds (every film/*.cpp is an XPU source).
#include "film/pair_table.h"

#include "core/parallel.h"

namespace rime::film {

namespace {

// Free functions: nvcc's extended lambdas cannot live in constructors.
void countPairs(core::Device device, const OperatorContext c, uint64_t* count) {
    const int64_t n = c.targetCount;
    core::ParallelFor(device, n + 1, RIME_XPU_LAMBDA(int64_t i) {
        uint64_t k = 0;
        if (i < n) c.forEachPair(i, [&](uint32_t, const core::Vec3f&, float) { ++k; });
        count[i] = k;
    });
}

void fillPairs(core::Device device, const OperatorContext c, const uint64_t* offsets,
               uint32_t* source, core::Vec3f* gradW, core::Vec3f* gradWSource, float* lap) {
    core::ParallelFor(device, c.targetCount, RIME_XPU_LAMBDA(int64_t i) {
        uint64_t k = offsets[i];
        const core::Vec3f xa = c.targetP[i];
        c.forEachPair(i, [&](uint32_t b, const core::Vec3f& gw, float r3) {
            source[k] = b;
            gradW[k] = gw;
            gradWSource[k] = gradWInSourcePlane(c, xa, b);
            // The expression laplacianAt evaluates, so cached and uncached sums agree bit for bit.
            lap[k] = c.source.area[b] * 2.0f * length(gw) / r3;
            ++k;
        });
    });
}

}  // namespace

PairTable::PairTable(core::Device device, const OperatorContext& c) {
    const int64_t n = c.targetCount;
    // Counts in n + 1 slots (the last 0), so the scan leaves the total in offsets[n].
    core::Buffer<uint64_t> counts(device, n + 1);
    countPairs(device, c, counts.data());
    mOffsets = core::Buffer<uint64_t>(device, n + 1);
    const uint64_t total = core::ExclusiveScan(device, counts.data(), mOffsets.data(), n + 1);
    mSource = core::Buffer<uint32_t>(device, static_cast<int64_t>(total));
    mGradW = core::Buffer<core::Vec3f>(device, static_cast<int64_t>(total));
    mGradWSource = core::Buffer<core::Vec3f>(device, static_cast<int64_t>(total));
    mLapWeight = core::Buffer<float>(device, static_cast<int64_t>(total));
    fillPairs(device, c, mOffsets.data(), mSource.data(), mGradW.data(), mGradWSource.data(),
              mLapWeight.data());
}

}  // namespace rime::film
