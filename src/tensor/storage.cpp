#include "tensor/storage.hpp"

#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <new>
#include <utility>

#include "tensor/block_cache.hpp"
#include "tensor/packed_gemm.hpp"
#include "tensor/storage_poison.hpp"

DG_NAMESPACE_BEGIN

namespace {
constexpr size_t kAlign = 64;
std::atomic<int64_t> g_live{0};
std::atomic<int64_t> g_peak{0};
std::atomic<bool> g_poison{false};
}  // namespace

namespace {
// Activations below block_cache::kMinBytes (batch 1 has nothing larger) are allocated and
// freed every step. glibc's defaults may hand freed memory back to the kernel (heap trimming),
// so every step would page-fault its activations in again, which costs more than the
// arithmetic at batch 1. Keep freed memory in the process instead: never trim the heap.
// Larger buffers live in block_cache, for the reasons given there.
const bool g_malloc_tuned = [] {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return true;
}();
}  // namespace

Storage::Storage(int64_t count) : count_(count) {
  const size_t bytes = static_cast<size_t>(count) * sizeof(real);
  const size_t rounded = (bytes + kAlign - 1) / kAlign * kAlign;  // aligned_alloc needs a multiple
  if (rounded >= block_cache::kMinBytes) {
    data_ = static_cast<real*>(block_cache::allocate(rounded));
  } else if (rounded > 0) {
    data_ = static_cast<real*>(std::aligned_alloc(kAlign, rounded));
    if (!data_) throw std::bad_alloc();
  }
  if (g_poison.load(std::memory_order_relaxed)) [[unlikely]]
    std::fill(data_, data_ + count, std::numeric_limits<real>::quiet_NaN());
  const int64_t now = g_live.fetch_add(static_cast<int64_t>(bytes)) + static_cast<int64_t>(bytes);
  int64_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
}

Storage::~Storage() {
  const size_t bytes = static_cast<size_t>(count_) * sizeof(real);
  const size_t rounded = (bytes + kAlign - 1) / kAlign * kAlign;
  if (rounded >= block_cache::kMinBytes) block_cache::release(data_, rounded);
  else std::free(data_);
  g_live.fetch_sub(count_ * static_cast<int64_t>(sizeof(real)));
}

void Storage::set_pack(std::shared_ptr<const PackedMatrix> pack, int64_t offset) const {
  pack_ = std::move(pack);
  pack_offset_ = offset;
}

void Storage::drop_pack() const {
  pack_.reset();
}

int64_t Storage::live_bytes() { return g_live.load(); }
int64_t Storage::peak_bytes() { return g_peak.load(); }
void Storage::reset_peak() { g_peak.store(g_live.load()); }
void set_storage_poison(bool on) { g_poison.store(on); }

DG_NAMESPACE_END
