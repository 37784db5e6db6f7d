#include "train/distributed.hpp"

#include <cstdlib>
#include <cstring>
#include <type_traits>

#include "tensor/timing.hpp"

DG_NAMESPACE_BEGIN

static_assert(std::is_same_v<real, float>, "the gradient sums are float32 (src/train is built with real = float)");

bool Communicator::any(bool flag) {
  double v = flag ? 1 : 0;
  sum(&v, 1);
  return v > 0;
}

void SingleProcess::abort(int code) { std::exit(code); }

uint64_t parameter_checksum(const AdamW& optim) {
  uint64_t h = 1469598103934665603ull;
  for (const AdamW::Slot& s : optim.slots()) {
    const Tensor& v = s.param.value();
    const auto* bytes = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < sizeof(real) * static_cast<size_t>(v.numel()); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  }
  return h;
}

Share batch_share(int64_t batch, int rank, int ranks) {
  DG_CHECK(ranks >= 1 && rank >= 0 && rank < ranks, "batch_share: rank ", rank, " of ", ranks);
  DG_CHECK(batch >= ranks, "a global batch of ", batch, " cannot be shared by ", ranks,
           " ranks (each needs at least one sample): raise train.batch_size or start fewer ranks");
  const int64_t base = batch / ranks, extra = batch % ranks;
  return {rank * base + std::min<int64_t>(rank, extra), base + (rank < extra ? 1 : 0)};
}

GradientSum::GradientSum(AdamW& optim, Communicator& comm, int64_t bucket_bytes) : optim_(optim), comm_(comm) {
  const int64_t per_bucket = std::max<int64_t>(1, bucket_bytes / static_cast<int64_t>(sizeof(float)));
  int64_t total = 0, bucket_begin = 0;
  for (const AdamW::Slot& s : optim.slots()) {
    total += s.param.value().numel();
    if (total - bucket_begin >= per_bucket) {  // buckets end at parameter boundaries
      buckets_.push_back({bucket_begin, total - bucket_begin});
      bucket_begin = total;
    }
  }
  if (total > bucket_begin) buckets_.push_back({bucket_begin, total - bucket_begin});
  flat_.resize(static_cast<size_t>(total));
}

double GradientSum::operator()(double share_loss, double fraction) {
  std::vector<AdamW::Slot>& slots = optim_.slots();
  // Which parameters got a gradient anywhere, and the loss: one small sum, which is also where
  // a fast rank waits for the slow ones.
  std::vector<double> head(slots.size() + 1);  // (parameters + 1,)
  for (size_t i = 0; i < slots.size(); ++i) head[i] = slots[i].param.grad().defined() ? 1 : 0;
  head.back() = share_loss * fraction;
  const auto t0 = std::chrono::steady_clock::now();
  comm_.sum(head.data(), static_cast<int64_t>(head.size()));
  wait_seconds += seconds_since(t0);

  const float f = static_cast<float>(fraction);
  int64_t at = 0;
  for (const AdamW::Slot& s : slots) {  // flat_ = fraction · gradient, 0 where there is none
    const int64_t n = s.param.value().numel();
    float* out = flat_.data() + at;
    if (s.param.grad().defined()) {
      const float* g = s.param.grad().data();
      for (int64_t k = 0; k < n; ++k) out[k] = f * g[k];
    } else {
      std::memset(out, 0, sizeof(float) * static_cast<size_t>(n));
    }
    at += n;
  }
  std::vector<float*> buffers;
  std::vector<int64_t> sizes;
  for (const auto& [begin, size] : buckets_) {
    buffers.push_back(flat_.data() + begin);
    sizes.push_back(size);
  }
  const auto t1 = std::chrono::steady_clock::now();
  comm_.sum(buffers, sizes);
  allreduce_seconds += seconds_since(t1);

  at = 0;
  for (size_t i = 0; i < slots.size(); ++i) {
    Var& p = slots[i].param;
    const int64_t n = p.value().numel();
    if (head[i] > 0) {  // a fresh tensor: the backward pass's may be shared (BackwardContext::add)
      Tensor g = Tensor::empty(p.value().shape(), "grad");  // shaped like the parameter
      std::memcpy(g.data(), flat_.data() + at, sizeof(float) * static_cast<size_t>(n));
      p.grad() = g;
    }
    at += n;
  }
  return head.back();
}

DG_NAMESPACE_END
