// CUDA side of the templated primitives (ParallelFor, Reduce). Included by
// parallel.h only in translation units that nvcc compiles with RIME_CUDA on.
#pragma once

#include <cuda_runtime.h>

#include <cstdint>
#include <sstream>
#include <vector>

#include "../error.h"

namespace rime::core::cuda {

inline void check(cudaError_t e, const char* what, const char* file, int line) {
    if (e == cudaSuccess) return;
    std::ostringstream s;
    s << what << " failed at " << file << ":" << line << ": " << cudaGetErrorString(e);
    throw CudaError(s.str());
}
#define RIME_CUDA_CHECK(x) ::rime::core::cuda::check((x), #x, __FILE__, __LINE__)

inline constexpr int kThreads = 256;

template <typename F>
__global__ void forKernel(int64_t n, F f) {
    const int64_t i = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
    if (i < n) f(i);
}

template <typename F>
void launch(int64_t n, F f) {
    const int64_t blocks = (n + kThreads - 1) / kThreads;
    forKernel<<<static_cast<unsigned>(blocks), kThreads>>>(n, f);
    RIME_CUDA_CHECK(cudaGetLastError());
#if !defined(NDEBUG)
    RIME_CUDA_CHECK(cudaDeviceSynchronize());  // attribute faults to their launch
#endif
}

// One CUDA block folds one kBlock-sized slice of the input (the same slices
// as the CPU backend); each thread folds a strided subsequence, then a fixed
// shared-memory tree combines the threads. The order depends only on n, so
// the result is the same on every run.
template <int BlockElems, typename T, typename F, typename Op>
__global__ void reduceKernel(int64_t n, T identity, F f, Op op, T* partial) {
    __shared__ T shared[kThreads];
    const int64_t base = static_cast<int64_t>(blockIdx.x) * BlockElems;
    T acc = identity;
    for (int k = threadIdx.x; k < BlockElems; k += kThreads) {
        const int64_t i = base + k;
        if (i < n) acc = op(acc, f(i));
    }
    shared[threadIdx.x] = acc;
    __syncthreads();
    for (int stride = kThreads / 2; stride > 0; stride /= 2) {
        if (threadIdx.x < stride) shared[threadIdx.x] = op(shared[threadIdx.x], shared[threadIdx.x + stride]);
        __syncthreads();
    }
    if (threadIdx.x == 0) partial[blockIdx.x] = shared[0];
}

template <typename T, typename F, typename Op>
T reduce(int64_t n, T identity, F f, Op op) {
    constexpr int64_t kElems = 4096;  // == core::kBlock
    const int64_t blocks = (n + kElems - 1) / kElems;
    T* partial = nullptr;
    RIME_CUDA_CHECK(cudaMalloc(&partial, sizeof(T) * blocks));
    reduceKernel<kElems><<<static_cast<unsigned>(blocks), kThreads>>>(n, identity, f, op, partial);
    cudaError_t launchError = cudaGetLastError();
    std::vector<T> host(static_cast<size_t>(blocks));
    cudaError_t copyError = cudaMemcpy(host.data(), partial, sizeof(T) * blocks, cudaMemcpyDeviceToHost);
    cudaFree(partial);
    RIME_CUDA_CHECK(launchError);
    RIME_CUDA_CHECK(copyError);
    T total = identity;
    for (const T& p : host) total = op(total, p);  // block order, as on the CPU
    return total;
}

}  // namespace rime::core::cuda
