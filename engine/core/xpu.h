// RIME_XPU marks functions callable from both host and device code.
// Only this header knows CUDA's keywords: under nvcc they become
// __host__ __device__, under a host compiler they vanish, so the same
// kernel source compiles with g++ for the CPU backend (pbrt-v4's technique).
#pragma once

#if defined(__CUDACC__)
#define RIME_XPU __host__ __device__
#define RIME_GPU __device__
#define RIME_XPU_INLINE __host__ __device__ __forceinline__
#else
#define RIME_XPU
#define RIME_GPU
#define RIME_XPU_INLINE inline
#endif

// Defined during nvcc's device compilation pass only.
#if defined(__CUDA_ARCH__)
#define RIME_DEVICE_CODE 1
#endif

// A loop unrolled n times by nvcc, so that several iterations' loads are in flight at once
// (latency-bound neighbour loops); nothing for the host compiler. The iterations' order, and
// so the bits of a sum, are the loop's.
#define RIME_PRAGMA_TEXT(x) #x
#if defined(__CUDA_ARCH__)  // the device pass only: the host compiler warns of the pragma
#define RIME_UNROLL(n) _Pragma(RIME_PRAGMA_TEXT(unroll n))
#else
#define RIME_UNROLL(n)
#endif

// A by-value capturing lambda that can run on either device.
#define RIME_XPU_LAMBDA [=] RIME_XPU
