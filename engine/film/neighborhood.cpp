#include "film/neighborhood.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/warp.h"

namespace rime::film {

using core::Vec3f;

Neighborhood findNeighbors(const spatial::HashGrid& sourceGrid, core::Span<const Vec3f> targets,
                           float radius) {
    if (!(radius > 0.0f)) throw InputError("film neighbourhood: radius must be positive");
    const core::Device dev = sourceGrid.device();
    const spatial::HashGridView grid = sourceGrid.view();
    const int64_t n = targets.size();
    const Vec3f* x = targets.data();
    Neighborhood nb;
    nb.radius = radius;
    nb.offsets = core::Buffer<uint64_t>(dev, n + 1);
    uint64_t* offsets = nb.offsets.data();
    // On CUDA a warp per target where the sources are dense (E points among L: hundreds of
    // neighbours each), or where the targets are few (kWarpPerTargetMax); the lists are the same
    // either way.
    // Dense sources: the lanes share each cell's points; sparse ones: the lanes take the cells.
    const bool denseSources = grid.pointCount > 4 * n;
    const bool warpPerTarget = dev == core::Device::Cuda && (denseSources || n <= kWarpPerTargetMax);
    if (warpPerTarget) {
        // (Only CUDA runs these kernels: forEachNeighborInWarp is a warp-wide call.)
        core::ParallelFor(dev, (n + 1) * core::kWarpLanes, RIME_XPU_LAMBDA(int64_t t) {
            const int64_t i = t / core::kWarpLanes;
            const int lane = static_cast<int>(t % core::kWarpLanes);
            uint32_t c = 0;
            if (i < n)
                c = denseSources ? spatial::forEachNeighborInWarp(grid, x[i], radius, lane, [](uint32_t, uint32_t) {})
                                 : spatial::forEachNeighborCellsInWarp(grid, x[i], radius, lane,
                                                                       [](uint32_t, uint32_t) {});
            if (lane == 0) offsets[i] = c;
        });
    } else {
        core::ParallelFor(dev, n + 1, RIME_XPU_LAMBDA(int64_t i) {
            uint64_t c = 0;
            if (i < n) grid.forEachNeighbor(x[i], radius, [&](uint32_t, const Vec3f&, float) { ++c; });
            offsets[i] = c;
        });
    }
    const uint64_t total = core::ExclusiveScan(dev, offsets, offsets, n + 1);
    if (total > 0xFFFFFFFFull) throw InputError("film neighbourhood: more than 2^32 pairs");
    nb.indices = core::Buffer<uint32_t>(dev, static_cast<int64_t>(total));
    uint32_t* indices = nb.indices.data();
    if (warpPerTarget) {
        core::ParallelFor(dev, n * core::kWarpLanes, RIME_XPU_LAMBDA(int64_t t) {
            const int64_t i = t / core::kWarpLanes;
            const uint64_t w = offsets[i];
            const int lane = static_cast<int>(t % core::kWarpLanes);
            auto put = [&](uint32_t j, uint32_t rank) { indices[w + rank] = j; };
            if (denseSources) spatial::forEachNeighborInWarp(grid, x[i], radius, lane, put);
            else spatial::forEachNeighborCellsInWarp(grid, x[i], radius, lane, put);
        });
    } else {
        core::ParallelFor(dev, n, RIME_XPU_LAMBDA(int64_t i) {
            uint64_t w = offsets[i];
            grid.forEachNeighbor(x[i], radius, [&](uint32_t j, const Vec3f&, float) { indices[w++] = j; });
        });
    }
    return nb;
}

}  // namespace rime::film
