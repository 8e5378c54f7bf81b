// A pointer and a length that kernels on either device can index. Buffers
// hand these to kernels; kernels never see std::vector or owning types.
#pragma once

#include <cstdint>

#include "xpu.h"

namespace rime::core {

template <typename T>
struct Span {
    T* ptr = nullptr;
    int64_t count = 0;

    RIME_XPU_INLINE T& operator[](int64_t i) const { return ptr[i]; }
    RIME_XPU_INLINE int64_t size() const { return count; }
    RIME_XPU_INLINE T* data() const { return ptr; }
    RIME_XPU_INLINE T* begin() const { return ptr; }
    RIME_XPU_INLINE T* end() const { return ptr + count; }
    RIME_XPU_INLINE operator Span<const T>() const { return {ptr, count}; }
};

}  // namespace rime::core
