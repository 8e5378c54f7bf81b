// The unpreconditioned fused BiCGSTAB (krylov.cpp) as one kernel on one thread-block cluster
// (Hopper, sm_90): up to 16 blocks of 1 024 threads, co-scheduled by the hardware, that separate
// the three dependent passes of an iteration with the cluster's hardware barrier and exchange
// their partial dot products through distributed shared memory. Why: on the small systems of a
// 20k-L film (1 200 rows) an iteration's passes as launched kernels cost three launches each,
// and session 9's grid-wide persistent kernel (a software barrier of atomics and polling in L2
// over 150 blocks, the vectors in global memory) still took ~18 us an iteration (ncu, session
// 10). Included by krylov.cpp in CUDA translation units only. `Steps` supplies the launched
// passes' scalar steps (alpha, omega and the iteration's end).
//
// Block b owns rows [b R, (b + 1) R) (R a power of two, at most kMaxRowsPerBlock) and keeps its
// slices of the iteration's vectors (r, p, v, s, t, x) in its shared memory: a product gathers
// column j from block j / R's shared memory (distributed shared memory) instead of L2, whose
// round trips were 44% of the stalls. Each row gets a group of 1 024 / R lanes (at most 32), so
// every row of a block runs at once. The matrix stays in global memory (read-only, cached in L1
// after the first iteration). Warp 0 of every block folds the block partials in the same fixed
// order, so every block derives the same alpha, omega, beta and stop decision. The barrier
// (arrive.release / wait.acquire) orders each pass's shared-memory writes before the next
// pass's reads. Measured (H100, session 10, the 20k bench): 7.50 ms a frame against 8.23 ms with
// the grid kernel, in the same call.
#pragma once

#include <cooperative_groups.h>
#include <cuda_runtime.h>

#include "core/cuda/launch.cuh"
#include "core/warp.h"

namespace rime::film::cluster {

inline constexpr int kThreads = 1024;
inline constexpr int kWarps = kThreads / 32;
inline constexpr int kMaxBlocks = 16;  // H100's largest (non-portable) cluster
inline constexpr int kMaxRowsPerBlock = 256;
inline constexpr int64_t kMaxRows = int64_t(kMaxBlocks) * kMaxRowsPerBlock;

// The set-up's vectors (global memory): r0, the iterate x (updated in place), and the first r,
// p and v (copied into the blocks' slices).
struct Vectors {
    const double* r0;
    double* x;
    const double* r;
    const double* p;
    const double* v;
};

// One pass's reduction, called by every thread with its (a, b): the block's sums (fixed
// core::WarpSum trees) into `slot` (this block's shared memory), the cluster barrier, then warp 0 folds every block's slot in
// block order (lane k reads block k's, then a fixed tree: every block gets the same bits), runs
// step(&scalars, a, b), and every thread reads the scalars back. Why warp 0 alone: with every
// warp folding and stepping, those repeated instructions outnumbered the product's (ncu,
// session 10: ~1 000 instructions a warp an iteration, 0.25 issued a cycle).
template <typename Scalars, typename Step>
__device__ inline void passReduction(cooperative_groups::cluster_group& cluster, double a, double b, double* warpSums,
                                     double* slot, Scalars* shared, Scalars& sc, Step step) {
    const int lane = static_cast<int>(threadIdx.x) % 32, warp = static_cast<int>(threadIdx.x) / 32;
    a = core::WarpSum(a, 32);
    b = core::WarpSum(b, 32);
    if (lane == 0) {
        warpSums[warp] = a;
        warpSums[kWarps + warp] = b;
    }
    __syncthreads();
    if (warp == 0) {
        a = core::WarpSum(warpSums[lane], 32);
        b = core::WarpSum(warpSums[kWarps + lane], 32);
        if (lane == 0) {
            slot[0] = a;
            slot[1] = b;
        }
    }
    cluster.sync();
    if (warp == 0) {
        double va = 0.0, vb = 0.0;
        if (static_cast<unsigned>(lane) < cluster.num_blocks()) {
            const double* remote = cluster.map_shared_rank(slot, lane);
            va = remote[0];
            vb = remote[1];
        }
        va = core::WarpSum(va, 32);
        vb = core::WarpSum(vb, 32);
        if (lane == 0) {
            step(&sc, va, vb);
            *shared = sc;
        }
    }
    __syncthreads();
    sc = *shared;
}

// The block's vector slices, in shared memory.
struct Slices {
    double r[kMaxRowsPerBlock];
    double p[2][kMaxRowsPerBlock];
    double v[2][kMaxRowsPerBlock];
    double s[kMaxRowsPerBlock];
    double t[kMaxRowsPerBlock];
    double x[kMaxRowsPerBlock];  // the iterate, written back at the end: no global store in the
                                 // loop for the barriers' release to wait for
};

template <typename Scalars, typename Steps, int kRowLanes>
__global__ void __launch_bounds__(kThreads, 1)
    bicgstabKernel(SparseMatrixView A, Vectors vec, Scalars* scalarsOut, int maxIterations, int rowShift) {
    namespace cg = cooperative_groups;
    cg::cluster_group cluster = cg::this_cluster();
    __shared__ Slices mine;
    __shared__ double warpSums[2 * kWarps];
    __shared__ double partial[3][2];  // this block's sums for the three passes
    __shared__ Scalars shared;        // warp 0's scalars after each pass, for every thread
    const int64_t n = A.rows;
    const int rowsPerBlock = 1 << rowShift;
    const unsigned rowMask = static_cast<unsigned>(rowsPerBlock - 1);
    const int64_t first = static_cast<int64_t>(cluster.block_rank()) << rowShift;
    // This thread's row (a group of kRowLanes lanes each) and its place in the block's slice.
    const int local = static_cast<int>(threadIdx.x) / kRowLanes;
    const int groupLane = static_cast<int>(threadIdx.x) % kRowLanes;
    const int64_t i = first + local;
    const bool row = local < rowsPerBlock && i < n;
    const bool leader = row && groupLane == 0;
    // Pointers to column j's entry in its block's slice of a vector: block j >> rowShift.
    auto remote = [&](const double* slice, uint32_t j) {
        return cluster.map_shared_rank(slice, static_cast<int>(j >> rowShift)) + (j & rowMask);
    };
    // The slices of r, p and v (the set-up's, in global memory); every block's before any gather.
    for (int k = threadIdx.x; k < rowsPerBlock; k += kThreads) {
        const int64_t g = first + k;
        mine.r[k] = g < n ? vec.r[g] : 0.0;
        mine.p[0][k] = g < n ? vec.p[g] : 0.0;
        mine.v[0][k] = g < n ? vec.v[g] : 0.0;
        mine.x[k] = g < n ? vec.x[g] : 0.0;
    }
    cluster.sync();
    const uint64_t kBegin = row ? A.offsets[i] : 0, kEnd = row ? A.offsets[i + 1] : 0;
    const double diagonal = row ? A.diagonal[i] : 0.0, r0i = row ? vec.r0[i] : 0.0;
    Scalars sc = *scalarsOut;  // the set-up's (written by the kernel before this one)
    int cur = 0;
    while (!sc.stop && sc.iterations < maxIterations) {
        const double* p = mine.p[cur];
        const double* v = mine.v[cur];
        double* pNew = mine.p[1 - cur];
        double* vNew = mine.v[1 - cur];
        const double beta = sc.beta, omega = sc.omega;
        // 1. pNew = r + beta (p - omega v) on the fly, vNew = A pNew, r0 . vNew.
        double acc = 0.0;
#pragma unroll 4  // several entries' gathers in flight before the first use
        for (uint64_t k = kBegin + groupLane; k < kEnd; k += kRowLanes) {
            const uint32_t j = __ldg(A.columns + k);
            acc += __ldg(A.values + k) * (*remote(mine.r, j) + beta * (*remote(p, j) - omega * *remote(v, j)));
        }
        acc = core::WarpSum(acc, kRowLanes);
        double dot = 0.0;
        if (leader) {
            const double pi = mine.r[local] + beta * (p[local] - omega * v[local]);
            pNew[local] = pi;
            const double vi = diagonal * pi + acc;
            vNew[local] = vi;
            dot = r0i * vi;
        }
        passReduction(cluster, dot, 0.0, warpSums, partial[0], &shared, sc,
                      [](Scalars* c, double r0v, double) { Steps::alpha(c, r0v); });
        if (sc.stop) break;  // breakdown: every thread has the same scalars
        const double alpha = sc.alpha;
        // 2. s = r - alpha vNew on the fly, t = A s, t . t and t . s.
        acc = 0.0;
#pragma unroll 4
        for (uint64_t k = kBegin + groupLane; k < kEnd; k += kRowLanes) {
            const uint32_t j = __ldg(A.columns + k);
            acc += __ldg(A.values + k) * (*remote(mine.r, j) - alpha * *remote(vNew, j));
        }
        acc = core::WarpSum(acc, kRowLanes);
        double tt = 0.0, ts = 0.0;
        if (leader) {
            const double si = mine.r[local] - alpha * vNew[local];
            mine.s[local] = si;
            const double ti = diagonal * si + acc;
            mine.t[local] = ti;
            tt = ti * ti;
            ts = ti * si;
        }
        // Every block's reads of this block's r (pass 2's gathers) end at this reduction's
        // barrier, before pass 3 overwrites it.
        passReduction(cluster, tt, ts, warpSums, partial[1], &shared, sc,
                      [](Scalars* c, double ttAll, double tsAll) { Steps::omega(c, ttAll, tsAll); });
        const double omegaNew = sc.omega;
        // 3. x += alpha pNew + omega s, r = s - omega t, r . r and r . r0 (the block's own rows).
        double rr = 0.0, rr0 = 0.0;
        if (leader) {
            const double si = mine.s[local];
            mine.x[local] += alpha * pNew[local] + omegaNew * si;
            const double ri = si - omegaNew * mine.t[local];
            mine.r[local] = ri;
            rr = ri * ri;
            rr0 = ri * r0i;
        }
        passReduction(cluster, rr, rr0, warpSums, partial[2], &shared, sc,
                      [](Scalars* c, double rrAll, double rr0All) { Steps::finish(c, rrAll, rr0All); });
        cur = 1 - cur;
    }
    if (leader) vec.x[i] = mine.x[local];
    // No block may leave while another can still read its shared memory.
    cluster.sync();
    if (cluster.block_rank() == 0 && threadIdx.x == 0) *scalarsOut = sc;
}

// Launches bicgstabKernel on one cluster: R = the power of two >= n / kMaxBlocks (at least 32),
// ceil(n / R) blocks, 1 024 / R lanes a row (at most 32). Returns false, launching nothing, where
// n exceeds kMaxRows or a cluster of that size cannot be launched (the caller then runs the
// launched passes).
template <typename Scalars, typename Steps, int kRowLanes>
bool launchWith(const SparseMatrixView& A, const Vectors& vec, Scalars* sc, int maxIterations, int rowShift) {
    auto kernel = bicgstabKernel<Scalars, Steps, kRowLanes>;
    static const bool nonPortable =
        cudaFuncSetAttribute(kernel, cudaFuncAttributeNonPortableClusterSizeAllowed, 1) == cudaSuccess;
    const int64_t rowsPerBlock = int64_t(1) << rowShift;
    const int blocks = static_cast<int>((A.rows + rowsPerBlock - 1) / rowsPerBlock);
    if (blocks > (nonPortable ? kMaxBlocks : 8)) return false;
    cudaLaunchAttribute attribute{};
    attribute.id = cudaLaunchAttributeClusterDimension;
    attribute.val.clusterDim.x = static_cast<unsigned>(blocks);
    attribute.val.clusterDim.y = 1;
    attribute.val.clusterDim.z = 1;
    cudaLaunchConfig_t config{};
    config.gridDim = dim3(static_cast<unsigned>(blocks));
    config.blockDim = dim3(kThreads);
    config.dynamicSmemBytes = 0;
    config.stream = nullptr;
    config.attrs = &attribute;
    config.numAttrs = 1;
    int clusters = 0;
    if (cudaOccupancyMaxActiveClusters(&clusters, kernel, &config) != cudaSuccess || clusters < 1) {
        (void)cudaGetLastError();
        return false;
    }
    const cudaError_t e = cudaLaunchKernelEx(&config, kernel, A, vec, sc, maxIterations, rowShift);
    if (e != cudaSuccess) {
        (void)cudaGetLastError();  // clear it: the caller falls back to the launched passes
        return false;
    }
    core::detail::countLaunch();
    return true;
}

template <typename Scalars, typename Steps>
bool launchBicgstab(const SparseMatrixView& A, const Vectors& vec, Scalars* sc, int maxIterations) {
    if (A.rows < 1 || A.rows > kMaxRows) return false;
    int rowShift = 5;  // R >= 32
    while ((int64_t(1) << rowShift) * kMaxBlocks < A.rows) ++rowShift;
    switch (kThreads >> rowShift) {  // lanes a row
        case 4: return launchWith<Scalars, Steps, 4>(A, vec, sc, maxIterations, rowShift);
        case 8: return launchWith<Scalars, Steps, 8>(A, vec, sc, maxIterations, rowShift);
        case 16: return launchWith<Scalars, Steps, 16>(A, vec, sc, maxIterations, rowShift);
        default: return launchWith<Scalars, Steps, 32>(A, vec, sc, maxIterations, rowShift);
    }
}

}  // namespace rime::film::cluster
