// The unpreconditioned fused BiCGSTAB (krylov.cpp) as one persistent CUDA kernel: every block
// stays resident (a cooperative launch guarantees it) and the three dependent passes of an
// iteration are separated by grid-wide barriers instead of kernel boundaries. Why: on the small
// systems of a 20k-L film (1 200 rows) each pass is a ~5 us latency chain, so an iteration cost
// three launches' start-up and tail; here it costs three barriers and no launch, and the host
// reads nothing until the solve ends. Included by krylov.cpp in CUDA translation units only.
//
// Every block folds the same partials in the same order, so every block derives the same
// alpha, omega, beta and stop decision: no scalar round trip through memory, and the loop's
// exit is uniform. Vectors written by other blocks are read with __ldcg (past L1, which is not
// coherent between SMs).
#pragma once

#include <cuda_runtime.h>

#include <cfloat>

#include "core/cuda/launch.cuh"

namespace rime::film::persistent {

inline constexpr int kThreads = core::cuda::kThreads;
inline constexpr int kWarps = kThreads / 32;

struct Vectors {
    const double* b;
    const double* r0;
    double* x;
    double* r;
    double* p[2];
    double* v[2];
    double* s;
    double* t;
};

// A block's partial sums for the three passes (two values each, the first pass uses one).
struct Partials {
    double* first;   // gridDim.x x 2
    double* second;  // gridDim.x x 2
    double* third;   // gridDim.x x 2
};

// Grid-wide barrier on (count, generation), both zero at launch.
__device__ inline void gridSync(unsigned* count, unsigned* generation) {
    __syncthreads();
    if (threadIdx.x == 0) {
        const unsigned gen = atomicAdd(generation, 0u);  // read before arriving: it cannot move on without us
        __threadfence();                                 // this block's writes, visible before it arrives
        if (atomicAdd(count, 1u) == gridDim.x - 1) {
            atomicExch(count, 0u);
            __threadfence();
            atomicAdd(generation, 1u);
        } else {
            while (atomicAdd(generation, 0u) == gen) __nanosleep(20);
        }
        __threadfence();
    }
    __syncthreads();
}

// The block's threads' (a, b) summed by a fixed tree, into shared[0] and shared[kThreads].
__device__ inline void blockTree(double a, double b, double* shared) {
    shared[threadIdx.x] = a;
    shared[kThreads + threadIdx.x] = b;
    __syncthreads();
    for (int stride = kThreads / 2; stride > 0; stride /= 2) {
        if (threadIdx.x < stride) {
            shared[threadIdx.x] += shared[threadIdx.x + stride];
            shared[kThreads + threadIdx.x] += shared[kThreads + threadIdx.x + stride];
        }
        __syncthreads();
    }
}

// The block's (a, b) sums of its threads' values into partial[2 blockIdx + {0, 1}].
__device__ inline void blockPartial(double a, double b, double* partial, double* shared) {
    blockTree(a, b, shared);
    if (threadIdx.x == 0) {
        partial[2 * blockIdx.x] = shared[0];
        partial[2 * blockIdx.x + 1] = shared[kThreads];
    }
}

// All blocks' partials folded (thread t: blocks t, t + kThreads, ...; then the tree), in every
// thread of every block.
__device__ inline void foldPartials(const double* partial, double* shared, double* a, double* b) {
    double sa = 0.0, sb = 0.0;
    for (unsigned k = threadIdx.x; k < gridDim.x; k += kThreads) {
        sa += __ldcg(partial + 2 * k);
        sb += __ldcg(partial + 2 * k + 1);
    }
    __syncthreads();  // `shared` may still hold this block's previous tree
    blockTree(sa, sb, shared);
    *a = shared[0];
    *b = shared[kThreads];
    __syncthreads();
}

// The warp's sum of its lanes' values, in every lane.
__device__ inline double warpTotal(double v) {
    for (int offset = 16; offset > 0; offset /= 2) v += __shfl_down_sync(0xffffffffu, v, offset);
    return __shfl_sync(0xffffffffu, v, 0);
}

template <typename BiCgStabScalars>
__global__ void __launch_bounds__(kThreads) bicgstabKernel(SparseMatrixView A, Vectors vec, Partials part,
                                                           BiCgStabScalars* sc, unsigned* barrier, int maxIterations) {
    __shared__ double shared[2 * kThreads];
    const int lane = static_cast<int>(threadIdx.x) % 32, warp = static_cast<int>(threadIdx.x) / 32;
    const int64_t n = A.rows;
    const int64_t rowStride = static_cast<int64_t>(gridDim.x) * kWarps;
    const int64_t firstRow = static_cast<int64_t>(blockIdx.x) * kWarps + warp;
    const int64_t elemStride = static_cast<int64_t>(gridDim.x) * kThreads;
    const int64_t firstElem = static_cast<int64_t>(blockIdx.x) * kThreads + threadIdx.x;
    // The set-up's scalars (written by the kernel before this one).
    int stop = sc->stop;
    const double tolerance = sc->tolerance, bnorm = sc->bnorm;
    double rho = sc->rho, alpha = 0.0, omega = 0.0, beta = 0.0, residual = sc->residual;
    int iterations = 0, cur = 0;
    while (!stop && iterations < maxIterations) {
        const double* p = vec.p[cur];
        const double* v = vec.v[cur];
        double* pNew = vec.p[1 - cur];
        double* vNew = vec.v[1 - cur];
        const double* r = vec.r;
        // 1. pNew = r + beta (p - omega v) on the fly, vNew = A pNew, r0 . vNew.
        double mine = 0.0;
        for (int64_t i = firstRow; i < n; i += rowStride) {
            double acc = 0.0;
            for (uint64_t k = A.offsets[i] + lane; k < A.offsets[i + 1]; k += 32) {
                const uint32_t j = A.columns[k];
                acc += A.values[k] * (__ldcg(r + j) + beta * (__ldcg(p + j) - omega * __ldcg(v + j)));
            }
            acc = warpTotal(acc);
            if (lane == 0) {
                const double pi = __ldcg(r + i) + beta * (__ldcg(p + i) - omega * __ldcg(v + i));
                pNew[i] = pi;
                const double vi = A.diagonal[i] * pi + acc;
                vNew[i] = vi;
                mine += vec.r0[i] * vi;
            }
        }
        blockPartial(mine, 0.0, part.first, shared);
        gridSync(barrier, barrier + 1);
        double r0v, unused;
        foldPartials(part.first, shared, &r0v, &unused);
        if (r0v == 0.0 || !(fabs(r0v) <= DBL_MAX)) {
            stop = 2;  // breakdown (or not finite): every block sees the same r0v
            break;
        }
        alpha = rho / r0v;
        // 2. s = r - alpha vNew on the fly, t = A s, t . t and t . s.
        double tt = 0.0, ts = 0.0;
        for (int64_t i = firstRow; i < n; i += rowStride) {
            double acc = 0.0;
            for (uint64_t k = A.offsets[i] + lane; k < A.offsets[i + 1]; k += 32) {
                const uint32_t j = A.columns[k];
                acc += A.values[k] * (__ldcg(r + j) - alpha * __ldcg(vNew + j));
            }
            acc = warpTotal(acc);
            if (lane == 0) {
                const double si = __ldcg(r + i) - alpha * __ldcg(vNew + i);
                vec.s[i] = si;
                const double ti = A.diagonal[i] * si + acc;
                vec.t[i] = ti;
                tt += ti * ti;
                ts += ti * si;
            }
        }
        blockPartial(tt, ts, part.second, shared);
        gridSync(barrier, barrier + 1);
        double ttAll, tsAll;
        foldPartials(part.second, shared, &ttAll, &tsAll);
        omega = ttAll > 0.0 ? tsAll / ttAll : 0.0;
        // 3. x += alpha pNew + omega s, r = s - omega t, r . r and r . r0.
        double rr = 0.0, rr0 = 0.0;
        for (int64_t i = firstElem; i < n; i += elemStride) {
            vec.x[i] += alpha * __ldcg(pNew + i) + omega * __ldcg(vec.s + i);
            const double ri = __ldcg(vec.s + i) - omega * __ldcg(vec.t + i);
            vec.r[i] = ri;
            rr += ri * ri;
            rr0 += ri * vec.r0[i];
        }
        blockPartial(rr, rr0, part.third, shared);
        gridSync(barrier, barrier + 1);
        double rrAll, rr0All;
        foldPartials(part.third, shared, &rrAll, &rr0All);
        ++iterations;
        residual = sqrt(rrAll) / bnorm;
        if (!(residual > tolerance)) {
            stop = 1;
        } else if (omega == 0.0) {
            stop = 2;
        } else {
            beta = (rr0All / rho) * (alpha / omega);
            rho = rr0All;
        }
        cur = 1 - cur;
    }
    if (blockIdx.x == 0 && threadIdx.x == 0) {
        sc->iterations = iterations;
        sc->residual = residual;
        sc->alpha = alpha;
        sc->omega = omega;
        sc->beta = beta;
        sc->rho = rho;
        sc->stop = stop;
    }
}

// Launches bicgstabKernel cooperatively with as many blocks as fit resident (at most one warp
// per row). Returns false, launching nothing, where a cooperative launch is not possible.
template <typename BiCgStabScalars>
bool launchBicgstab(const SparseMatrixView& A, const Vectors& vec, BiCgStabScalars* sc, double* partialStorage,
                    int64_t partialCapacity, unsigned* barrier, int maxIterations, int64_t* blocksUsed) {
    int device = 0, cooperative = 0, sms = 0, perSm = 0;
    if (cudaGetDevice(&device) != cudaSuccess) return false;
    if (cudaDeviceGetAttribute(&cooperative, cudaDevAttrCooperativeLaunch, device) != cudaSuccess || !cooperative)
        return false;
    if (cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device) != cudaSuccess) return false;
    if (cudaOccupancyMaxActiveBlocksPerMultiprocessor(&perSm, bicgstabKernel<BiCgStabScalars>, kThreads, 0) !=
            cudaSuccess ||
        perSm < 1)
        return false;
    const int64_t wanted = (A.rows + kWarps - 1) / kWarps;
    int64_t blocks = static_cast<int64_t>(sms) * perSm;
    if (wanted < blocks) blocks = wanted;
    if (blocks < 1) blocks = 1;
    if (6 * blocks > partialCapacity) blocks = partialCapacity / 6;
    *blocksUsed = blocks;
    Partials part{partialStorage, partialStorage + 2 * blocks, partialStorage + 4 * blocks};
    SparseMatrixView a = A;
    Vectors v = vec;
    int iters = maxIterations;
    void* args[] = {&a, &v, &part, &sc, &barrier, &iters};
    const cudaError_t e = cudaLaunchCooperativeKernel(reinterpret_cast<void*>(bicgstabKernel<BiCgStabScalars>),
                                                      dim3(static_cast<unsigned>(blocks)), dim3(kThreads), args, 0,
                                                      nullptr);
    if (e != cudaSuccess) {
        (void)cudaGetLastError();  // clear it: the caller falls back to the launched passes
        return false;
    }
    core::detail::countLaunch();
    return true;
}

}  // namespace rime::film::persistent
