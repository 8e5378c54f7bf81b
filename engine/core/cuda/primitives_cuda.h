// Host-callable entry points of the CUDA backend's non-templated primitives.
// Implemented in parallel_cuda.cu (the only file that includes CUB); only
// linked when RIME_HAS_CUDA is defined.
#pragma once

#include <cstdint>

namespace rime::core::cuda {

int32_t exclusiveScan(const int32_t* in, int32_t* out, int64_t n);
uint32_t exclusiveScan(const uint32_t* in, uint32_t* out, int64_t n);
int64_t exclusiveScan(const int64_t* in, int64_t* out, int64_t n);
uint64_t exclusiveScan(const uint64_t* in, uint64_t* out, int64_t n);
float exclusiveScan(const float* in, float* out, int64_t n);
double exclusiveScan(const double* in, double* out, int64_t n);

void sortByKey(uint32_t* keys, uint32_t* values, int64_t n, int keyBits);
void sortByKey(uint64_t* keys, uint32_t* values, int64_t n, int keyBits);

}  // namespace rime::core::cuda
