// Buffer<T>: an owning, typed, device-resident array. Structure-of-arrays
// data is a struct of Buffers (one per attribute). Moving between devices is
// always explicit: copyFromHost / toHost / to(Device).
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "error.h"
#include "memory.h"
#include "span.h"

namespace rime::core {

template <typename T>
class Buffer {
    static_assert(std::is_trivially_copyable_v<T>, "Buffer holds trivially copyable types");

public:
    Buffer() = default;
    Buffer(Device d, int64_t count) : mDevice(d) { allocate(count); }
    ~Buffer() { release(); }

    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;
    Buffer(Buffer&& o) noexcept { swap(o); }
    Buffer& operator=(Buffer&& o) noexcept {
        if (this != &o) {
            release();
            swap(o);
        }
        return *this;
    }

    static Buffer fromHost(Device d, std::span<const T> host) {
        Buffer b(d, static_cast<int64_t>(host.size()));
        b.copyFromHost(host);
        return b;
    }

    Device device() const { return mDevice; }
    int64_t size() const { return mCount; }
    bool empty() const { return mCount == 0; }
    T* data() { return mPtr; }
    const T* data() const { return mPtr; }
    Span<T> span() { return {mPtr, mCount}; }
    Span<const T> span() const { return {mPtr, mCount}; }

    // Reallocates to `count` elements; old contents are discarded.
    void resize(int64_t count) {
        if (count == mCount) return;
        release();
        allocate(count);
    }

    void zero() {
        if (mCount) deviceZero(mDevice, mPtr, bytes());
    }

    void copyFromHost(std::span<const T> host) {
        resize(static_cast<int64_t>(host.size()));
        if (mCount) deviceCopy(mPtr, mDevice, host.data(), Device::Cpu, bytes());
    }

    void copyToHost(std::span<T> host) const {
        if (static_cast<int64_t>(host.size()) != mCount)
            throw rime::Error("Buffer::copyToHost: size mismatch");
        if (mCount) deviceCopy(host.data(), Device::Cpu, mPtr, mDevice, bytes());
    }

    std::vector<T> toHost() const {
        std::vector<T> v(static_cast<std::size_t>(mCount));
        copyToHost(v);
        return v;
    }

    // A copy of this buffer on device `d`.
    Buffer to(Device d) const {
        Buffer b(d, mCount);
        if (mCount) deviceCopy(b.mPtr, d, mPtr, mDevice, bytes());
        return b;
    }

    std::size_t bytes() const { return static_cast<std::size_t>(mCount) * sizeof(T); }

private:
    void allocate(int64_t count) {
        mCount = count;
        mPtr = count ? static_cast<T*>(deviceAllocate(mDevice, bytes())) : nullptr;
    }
    void release() noexcept {
        if (mPtr) deviceDeallocate(mDevice, mPtr, bytes());
        mPtr = nullptr;
        mCount = 0;
    }
    void swap(Buffer& o) noexcept {
        std::swap(mDevice, o.mDevice);
        std::swap(mPtr, o.mPtr);
        std::swap(mCount, o.mCount);
    }

    Device mDevice = Device::Cpu;
    T* mPtr = nullptr;
    int64_t mCount = 0;
};

// fill(out) with `out` one T resident on `d` (a ReduceInto, say), then that T on the host: the
// one wait a device-side result costs.
template <typename T, typename Fill>
T readBack(Device d, Fill fill) {
    Buffer<T> out(d, 1);
    fill(out.data());
    T host{};
    deviceCopy(&host, Device::Cpu, out.data(), d, sizeof(T));
    return host;
}

}  // namespace rime::core
