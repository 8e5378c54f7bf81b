// Host-callable entry points of the CUDA backend's non-templated primitives.
// Implemented in parallel_cuda.cu (the only file that includes CUB); only
// linked when RIME_HAS_CUDA is defined.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rime::core::cuda {

// Integer scans use CUB. Float and double scans use the CPU backend's fixed
// kBlock blocks with a serial sum inside each block, so they are
// bit-identical to the CPU and to themselves run after run (CUB's
// decoupled look-back scan is not run-to-run deterministic for floats).
int32_t exclusiveScan(const int32_t* in, int32_t* out, int64_t n);
uint32_t exclusiveScan(const uint32_t* in, uint32_t* out, int64_t n);
int64_t exclusiveScan(const int64_t* in, int64_t* out, int64_t n);
uint64_t exclusiveScan(const uint64_t* in, uint64_t* out, int64_t n);
float exclusiveScan(const float* in, float* out, int64_t n);
double exclusiveScan(const double* in, double* out, int64_t n);
// The integer scan without reading anything back (the host does not wait).
void exclusiveScanOnDevice(const uint64_t* in, uint64_t* out, int64_t n);

void sortByKey(uint32_t* keys, uint32_t* values, int64_t n, int keyBits);
void sortByKey(uint64_t* keys, uint32_t* values, int64_t n, int keyBits);

// A device counter, zero between kernels, for reductions whose last block to finish folds the
// partials (one launch instead of two): the current stream slot's (concurrent.h). Allocated on
// first use, never freed.
unsigned* reductionTicket();

// Device scratch memory shared by the primitives (CUB temporary storage,
// partial sums, sort ping-pong buffers). It is one allocation per stream slot
// (concurrent.h), grown on demand and never shrunk, because cudaMalloc/cudaFree
// per call cost tens of microseconds and cudaFree synchronises the device. A
// lease takes the current slot's and locks it, so host threads calling
// primitives at the same time never share it. A slot's work is queued on its
// one stream, so kernels queued under a later lease run after those of an
// earlier one, even if the host has moved on. Leases must not nest (no
// primitive calls another while holding one).
class ScratchLease {
public:
    explicit ScratchLease(std::size_t bytes);
    ~ScratchLease();
    ScratchLease(const ScratchLease&) = delete;
    ScratchLease& operator=(const ScratchLease&) = delete;

    void* data() const { return mPtr; }

private:
    int mSlot;
    void* mPtr = nullptr;
};

}  // namespace rime::core::cuda
