// Large tensor buffers (≥ 1 MiB) come from here instead of the C heap.
//
// A training step allocates and frees the same few hundred activation and gradient buffers
// every step. On the C heap they share arenas with the small objects (tensor handles, graph
// nodes), which split the freed blocks so they cannot be reused whole: resident memory then
// depends on allocation order by chance — one 24-byte field added to a handle moved the
// peak from 1.09 to 1.38 GB. Returning them to the kernel instead (mmap/munmap) fixes the
// footprint but page-faults every buffer in again each step, which on this VM made a training
// step 3.5× slower.
//
// So large buffers are mapped separately and, when freed, kept in a cache keyed by their size
// (rounded to 64 KiB) for the next request that fits: the smallest free block of at least the
// request and at most twice it. The free cache is bounded by the
// peak of large bytes in use, so what the process holds stays within twice its real need.
#pragma once
#include <cstddef>
#include <cstdint>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN
namespace block_cache {

inline constexpr size_t kMinBytes = size_t{1} << 20;  // smaller requests go to the C heap

// A page-aligned block of at least `bytes`; throws std::bad_alloc.
void* allocate(size_t bytes);
// `bytes` as given to allocate().
void release(void* p, size_t bytes);

// Bytes mapped now (in use + cached) and held in the free cache.
int64_t mapped_bytes();
int64_t cached_bytes();
// Unmaps every cached block.
void trim();

}  // namespace block_cache
DG_NAMESPACE_END
