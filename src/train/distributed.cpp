#include "train/distributed.hpp"

#include <algorithm>
#include <chrono>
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

void Communicator::sum(const std::vector<float*>& buffers, const std::vector<int64_t>& sizes) {
  for (size_t i = 0; i < buffers.size(); ++i) start_sum(buffers[i], sizes[i]);
  finish_sums();
}

GradientSum::GradientSum(AdamW& optim, Communicator& comm, int64_t bucket_bytes) : optim_(optim), comm_(comm) {
  const int64_t per_bucket = std::max<int64_t>(1, bucket_bytes / static_cast<int64_t>(sizeof(float)));
  const std::vector<AdamW::Slot>& slots = optim.slots();
  int64_t total = 0;
  Bucket open;
  for (size_t i = 0; i < slots.size(); ++i) {
    slot_of_[slots[i].param.impl()] = i;
    offset_.push_back(total);
    bucket_of_.push_back(static_cast<int>(buckets_.size()));
    total += slots[i].param.value().numel();
    ++open.parameters;
    if (total - open.begin >= per_bucket) {  // buckets end at parameter boundaries
      open.size = total - open.begin;
      buckets_.push_back(open);
      open = Bucket{total};
    }
  }
  if (open.parameters > 0) {
    open.size = total - open.begin;
    buckets_.push_back(open);
  }
  flat_.resize(static_cast<size_t>(total));
  has_gradient_.assign(slots.size(), 0);
  copied_.assign(slots.size(), 0);
  next_bucket_ = static_cast<int>(buckets_.size());
}

void GradientSum::begin(double fraction) {
  fraction_ = fraction;
  std::fill(has_gradient_.begin(), has_gradient_.end(), 0);
  std::fill(copied_.begin(), copied_.end(), 0);
  for (Bucket& b : buckets_) b.waiting = b.parameters;
  next_bucket_ = static_cast<int>(buckets_.size());
}

void GradientSum::copy_in(size_t slot) {
  const Var& p = optim_.slots()[slot].param;
  const int64_t n = p.value().numel();
  float* out = flat_.data() + offset_[slot];  // (n,)
  if (p.grad().defined()) {
    const float* g = p.grad().data();  // (n,) the share's mean-loss gradient
    const float f = static_cast<float>(fraction_);
    for (int64_t k = 0; k < n; ++k) out[k] = f * g[k];
    has_gradient_[slot] = 1;
  } else {
    std::memset(out, 0, sizeof(float) * static_cast<size_t>(n));
  }
  copied_[slot] = 1;
  --buckets_[static_cast<size_t>(bucket_of_[slot])].waiting;
}

void GradientSum::start_ready_buckets(bool all) {
  while (next_bucket_ > 0 && (all || buckets_[static_cast<size_t>(next_bucket_ - 1)].waiting == 0)) {
    const Bucket& b = buckets_[static_cast<size_t>(--next_bucket_)];
    comm_.start_sum(flat_.data() + b.begin, b.size);
    values_summed += b.size;
    if (!all) values_overlapped += b.size;
  }
}

void GradientSum::ready(const std::vector<VarImpl*>& parameters) {
  bool any = false;
  for (const VarImpl* leaf : parameters) {
    auto found = slot_of_.find(leaf);
    if (found == slot_of_.end() || copied_[found->second]) continue;  // not AdamW's
    copy_in(found->second);
    any = true;
  }
  if (any) start_ready_buckets(false);
  comm_.progress();
}

double GradientSum::finish(double share_loss) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<AdamW::Slot>& slots = optim_.slots();
  for (size_t i = 0; i < slots.size(); ++i)
    if (!copied_[i]) copy_in(i);  // parameters the backward pass did not reach
  start_ready_buckets(true);

  std::vector<double> head(slots.size() + 1);  // (parameters + 1,) which got a gradient; the loss
  for (size_t i = 0; i < slots.size(); ++i) head[i] = has_gradient_[i];
  head.back() = share_loss * fraction_;
  comm_.sum(head.data(), static_cast<int64_t>(head.size()));
  comm_.finish_sums();
  exchange_seconds += seconds_since(t0);

  for (size_t i = 0; i < slots.size(); ++i) {
    Var& p = slots[i].param;
    if (head[i] > 0) {  // a fresh tensor: the backward pass's may be shared (BackwardContext::add)
      Tensor g = Tensor::empty(p.value().shape(), "grad");  // shaped like the parameter
      std::memcpy(g.data(), flat_.data() + offset_[i], sizeof(float) * static_cast<size_t>(p.value().numel()));
      p.grad() = g;
    }
  }
  return head.back();
}

DG_NAMESPACE_END
