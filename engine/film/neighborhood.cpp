#include "film/neighborhood.h"

#include "core/error.h"
#include "core/parallel.h"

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
    core::ParallelFor(dev, n + 1, RIME_XPU_LAMBDA(int64_t i) {
        uint64_t c = 0;
        if (i < n) grid.forEachNeighbor(x[i], radius, [&](uint32_t, const Vec3f&, float) { ++c; });
        offsets[i] = c;
    });
    const uint64_t total = core::ExclusiveScan(dev, offsets, offsets, n + 1);
    if (total > 0xFFFFFFFFull) throw InputError("film neighbourhood: more than 2^32 pairs");
    nb.indices = core::Buffer<uint32_t>(dev, static_cast<int64_t>(total));
    uint32_t* indices = nb.indices.data();
    core::ParallelFor(dev, n, RIME_XPU_LAMBDA(int64_t i) {
        uint64_t w = offsets[i];
        grid.forEachNeighbor(x[i], radius, [&](uint32_t j, const Vec3f&, float) { indices[w++] = j; });
    });
    return nb;
}

}  // namespace rime::film
