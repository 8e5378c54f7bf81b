// The eq. (12) pair geometry of an OperatorContext, evaluated once and cached: for every
// target A, the contributing sources B (normal filter passed, r > 0, inside the support) with
// ∇W̄(A,B) and the Laplacian weight a_B 2|∇W̄(A,B)| / |x_A − x_B|, in the neighbourhood's
// order. Why: OperatorContext::forEachPair re-derives the projection, the kernel derivative
// and two square roots on every call, and a solver that applies several operators per
// substep on geometry that changes far less often (the dendrite solver: never, on a flat
// patch; the film: once per geometry update) pays that cost four or five times per pair.
// The cached values are the same float expressions forEachPair computes, so results are
// bit-identical to the uncached operators.
#pragma once

#include <cstdint>

#include "core/buffer.h"
#include "core/device.h"
#include "core/vec.h"
#include "core/xpu.h"
#include "film/operators.h"

namespace rime::film {

struct PairView {
    const uint64_t* offsets = nullptr;  // targetCount + 1
    const uint32_t* source = nullptr;
    const core::Vec3f* gradW = nullptr;  // ∇W̄(A,B)
    const float* lapWeight = nullptr;    // a_B 2|∇W̄(A,B)| / |x_A − x_B|
    RIME_XPU_INLINE uint64_t begin(int64_t i) const { return offsets[i]; }
    RIME_XPU_INLINE uint64_t end(int64_t i) const { return offsets[i + 1]; }
};

class PairTable {
public:
    PairTable() = default;
    // Valid until the context's positions, normals, areas or neighbour lists change.
    PairTable(core::Device device, const OperatorContext& context);

    PairView view() const {
        return {mOffsets.data(), mSource.data(), mGradW.data(), mLapWeight.data()};
    }
    int64_t pairCount() const { return mSource.size(); }
    int64_t targetCount() const { return mOffsets.size() > 0 ? mOffsets.size() - 1 : 0; }

private:
    core::Buffer<uint64_t> mOffsets;
    core::Buffer<uint32_t> mSource;
    core::Buffer<core::Vec3f> mGradW;
    core::Buffer<float> mLapWeight;
};

}  // namespace rime::film
