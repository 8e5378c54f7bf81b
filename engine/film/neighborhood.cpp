#include "film/neighborhood.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/warp.h"

namespace rime::film {

using core::Vec3f;

namespace {

// How a list is searched. On CUDA a warp per target where the sources are dense (E points among
// L: hundreds of neighbours each), or where the targets are few (kWarpPerTargetMax); the lists
// are the same either way. Dense sources: the lanes share each cell's points; sparse ones: the
// lanes take the cells.
struct SearchMode {
    bool warpPerTarget = false, denseSources = false;
};

SearchMode modeFor(core::Device dev, const spatial::HashGridView& grid, int64_t n) {
    SearchMode m;
    m.denseSources = grid.pointCount > 4 * n;
    m.warpPerTarget = dev == core::Device::Cuda && (m.denseSources || n <= kWarpPerTargetMax);
    return m;
}

// offsets[i] = target i's neighbour count, offsets[n] = 0 (so the scan leaves the total there).
void countNeighbors(core::Device dev, const spatial::HashGridView grid, SearchMode mode, const Vec3f* x, int64_t n,
                    float radius, uint64_t* offsets) {
    if (mode.warpPerTarget) {
        // (Only CUDA runs these kernels: forEachNeighborInWarp is a warp-wide call.)
        const bool dense = mode.denseSources;
        core::ParallelFor(dev, (n + 1) * core::kWarpLanes, RIME_XPU_LAMBDA(int64_t t) {
            const int64_t i = t / core::kWarpLanes;
            const int lane = static_cast<int>(t % core::kWarpLanes);
            uint32_t c = 0;
            if (i < n)
                c = dense ? spatial::forEachNeighborInWarp(grid, x[i], radius, lane, [](uint32_t, uint32_t) {})
                          : spatial::forEachNeighborCellsInWarp(grid, x[i], radius, lane, [](uint32_t, uint32_t) {});
            if (lane == 0) offsets[i] = c;
        });
        return;
    }
    core::ParallelFor(dev, n + 1, RIME_XPU_LAMBDA(int64_t i) {
        uint64_t c = 0;
        if (i < n) grid.forEachNeighbor(x[i], radius, [&](uint32_t, const Vec3f&, float) { ++c; });
        offsets[i] = c;
    });
}

void fillNeighbors(core::Device dev, const spatial::HashGridView grid, SearchMode mode, const Vec3f* x, int64_t n,
                   float radius, const uint64_t* offsets, uint32_t* indices) {
    if (mode.warpPerTarget) {
        const bool dense = mode.denseSources;
        core::ParallelFor(dev, n * core::kWarpLanes, RIME_XPU_LAMBDA(int64_t t) {
            const int64_t i = t / core::kWarpLanes;
            const uint64_t w = offsets[i];
            const int lane = static_cast<int>(t % core::kWarpLanes);
            auto put = [&](uint32_t j, uint32_t rank) { indices[w + rank] = j; };
            if (dense) spatial::forEachNeighborInWarp(grid, x[i], radius, lane, put);
            else spatial::forEachNeighborCellsInWarp(grid, x[i], radius, lane, put);
        });
        return;
    }
    core::ParallelFor(dev, n, RIME_XPU_LAMBDA(int64_t i) {
        uint64_t w = offsets[i];
        grid.forEachNeighbor(x[i], radius, [&](uint32_t j, const Vec3f&, float) { indices[w++] = j; });
    });
}

// totals[q] = the last offset of list q: the lists' sizes side by side, for one copy.
struct ListEnds {
    const uint64_t* at[kMaxNeighborQueries] = {};
};

void gatherTotals(core::Device dev, ListEnds ends, int64_t count, uint64_t* totals) {
    core::ParallelFor(dev, count, RIME_XPU_LAMBDA(int64_t q) { totals[q] = *ends.at[q]; });
}

}  // namespace

void findNeighbors(std::span<const NeighborQuery> queries) {
    const int64_t count = static_cast<int64_t>(queries.size());
    if (count == 0) return;
    if (count > kMaxNeighborQueries) throw Error("film neighbourhood: too many lists in one batch");
    const core::Device dev = queries[0].sourceGrid->device();
    SearchMode modes[kMaxNeighborQueries];
    ListEnds ends;
    for (int64_t q = 0; q < count; ++q) {
        const NeighborQuery& query = queries[q];
        if (!(query.radius > 0.0f)) throw InputError("film neighbourhood: radius must be positive");
        if (query.sourceGrid->device() != dev) throw Error("film neighbourhood: the lists of one batch differ in device");
        const spatial::HashGridView grid = query.sourceGrid->view();
        const int64_t n = query.targets.size();
        Neighborhood& nb = *query.out;
        nb.radius = query.radius;
        nb.offsets = core::Buffer<uint64_t>(dev, n + 1);
        modes[q] = modeFor(dev, grid, n);
        countNeighbors(dev, grid, modes[q], query.targets.data(), n, query.radius, nb.offsets.data());
        core::ExclusiveScanOnDevice(dev, nb.offsets.data(), nb.offsets.data(), n + 1);
        ends.at[q] = nb.offsets.data() + n;
    }
    // The one wait: every list's size, to allocate its indices.
    core::Buffer<uint64_t> totalsOnDevice(dev, count);
    gatherTotals(dev, ends, count, totalsOnDevice.data());
    uint64_t totals[kMaxNeighborQueries];
    core::deviceCopy(totals, core::Device::Cpu, totalsOnDevice.data(), dev, sizeof(uint64_t) * count);
    for (int64_t q = 0; q < count; ++q) {
        const NeighborQuery& query = queries[q];
        if (totals[q] > 0xFFFFFFFFull) throw InputError("film neighbourhood: more than 2^32 pairs");
        Neighborhood& nb = *query.out;
        nb.indices = core::Buffer<uint32_t>(dev, static_cast<int64_t>(totals[q]));
        fillNeighbors(dev, query.sourceGrid->view(), modes[q], query.targets.data(), query.targets.size(),
                      query.radius, nb.offsets.data(), nb.indices.data());
    }
}

Neighborhood findNeighbors(const spatial::HashGrid& sourceGrid, core::Span<const Vec3f> targets, float radius) {
    Neighborhood nb;
    const NeighborQuery query{&sourceGrid, targets, radius, &nb};
    findNeighbors(std::span<const NeighborQuery>(&query, 1));
    return nb;
}

}  // namespace rime::film
