#include "tensor/block_cache.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <new>
#include <unordered_map>
#include <vector>

DG_NAMESPACE_BEGIN
namespace block_cache {

namespace {
constexpr size_t kGranule = size_t{64} << 10;

size_t rounded(size_t bytes) { return (bytes + kGranule - 1) / kGranule * kGranule; }

// A request takes the smallest free block of at least its size and at most kFitRatio times it:
// the bf16 buffers of mixed-precision training (half a float32 matrix of the same shape) then
// reuse the float32 blocks freed in the same step instead of mapping blocks of their own sizes,
// which would sit idle for the rest of it. A block keeps its own size for its whole life.
constexpr size_t kFitRatio = 2;

struct Cache {
  std::mutex mutex;
  std::map<size_t, std::vector<void*>> free;  // rounded size -> blocks, no empty lists
  std::unordered_map<void*, size_t> size_of;  // blocks handed out -> their mapped size
  int64_t mapped = 0, cached = 0, in_use = 0, peak_in_use = 0;
};

Cache& cache() {
  static Cache* c = new Cache;  // never destroyed: tensors may be freed during static destruction
  return *c;
}
}  // namespace

void* allocate(size_t bytes) {
  const size_t size = rounded(bytes);
  Cache& c = cache();
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    auto it = c.free.lower_bound(size);
    if (it != c.free.end() && it->first <= kFitRatio * size) {
      const size_t block = it->first;
      void* p = it->second.back();
      it->second.pop_back();
      if (it->second.empty()) c.free.erase(it);
      c.size_of[p] = block;
      c.cached -= static_cast<int64_t>(block);
      c.in_use += static_cast<int64_t>(block);
      c.peak_in_use = std::max(c.peak_in_use, c.in_use);
      return p;
    }
  }
  void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  madvise(p, size, MADV_HUGEPAGE);  // fewer page faults for the first touch; a hint only
  std::lock_guard<std::mutex> lock(c.mutex);
  c.size_of[p] = size;
  c.mapped += static_cast<int64_t>(size);
  c.in_use += static_cast<int64_t>(size);
  c.peak_in_use = std::max(c.peak_in_use, c.in_use);
  return p;
}

void release(void* p, size_t bytes) {
  if (!p) return;
  size_t size = rounded(bytes);
  Cache& c = cache();
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    if (auto it = c.size_of.find(p); it != c.size_of.end()) {  // always: `bytes` is what was asked
      size = it->second;
      c.size_of.erase(it);
    }
    c.in_use -= static_cast<int64_t>(size);
    if (c.cached + static_cast<int64_t>(size) <= c.peak_in_use) {
      c.free[size].push_back(p);
      c.cached += static_cast<int64_t>(size);
      return;
    }
    c.mapped -= static_cast<int64_t>(size);
  }
  munmap(p, size);
}

int64_t mapped_bytes() {
  std::lock_guard<std::mutex> lock(cache().mutex);
  return cache().mapped;
}

int64_t cached_bytes() {
  std::lock_guard<std::mutex> lock(cache().mutex);
  return cache().cached;
}

void trim() {
  Cache& c = cache();
  std::map<size_t, std::vector<void*>> blocks;
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    blocks.swap(c.free);
    c.mapped -= c.cached;
    c.cached = 0;
  }
  for (auto& [size, list] : blocks)
    for (void* p : list) munmap(p, size);
}

}  // namespace block_cache
DG_NAMESPACE_END
