// AdamW with torch.optim.AdamW semantics (amsgrad off):
//   θ ← θ·(1 − lr·wd)                          decoupled weight decay, before the moments
//   m ← β1 m + (1−β1) g;   v ← β2 v + (1−β2) g²
//   θ ← θ − (lr / (1−β1ᵗ)) · m / (√v / √(1−β2ᵗ) + eps)    eps added to the corrected √v
// Parameters whose gradient is undefined are skipped (as PyTorch skips grad = None).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "autograd/var.hpp"

DG_NAMESPACE_BEGIN

struct AdamWOptions {
  double lr = 1e-3, beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 1e-2;
};

class AdamW {
 public:
  // Parameters by name (checkpoint keys: /optim/exp_avg/<name>, /optim/exp_avg_sq/<name>).
  AdamW(std::vector<std::pair<std::string, Var>> params, AdamWOptions options);
  void step();
  void zero_grad();

  int64_t step_count() const { return step_; }
  void set_step_count(int64_t s) { step_ = s; }
  const AdamWOptions& options() const { return opt_; }
  AdamWOptions& options() { return opt_; }
  struct Slot {
    std::string name;
    Var param;
    Tensor exp_avg, exp_avg_sq;  // shaped like param
  };
  std::vector<Slot>& slots() { return slots_; }
  const std::vector<Slot>& slots() const { return slots_; }

 private:
  std::vector<Slot> slots_;
  AdamWOptions opt_;
  int64_t step_ = 0;
};

DG_NAMESPACE_END
