// An exponential moving average of the weights (Polyak averaging), the model a diffusion run
// samples from: a short run at a high learning rate ends with weights that still jump from
// batch to batch, and their average over the last few hundred steps is the better model.
//
//   a ← d·a + (1 − d)·θ   after optimizer step s, with d = min(decay, (1 + s) / (10 + s))
//
// The warm-up of d lets the average forget the initialisation within the first steps. The
// averages start as the weights at construction. swap() exchanges the averages with the live
// weights, so the same modules (forward, checkpoint writer) serve either without a second model.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "autograd/var.hpp"

DG_NAMESPACE_BEGIN

class WeightAverage {
 public:
  // decay in (0, 1): the weight of the old average per step (0.998 averages about 500 steps).
  WeightAverage(std::vector<std::pair<std::string, Var>> params, double decay);

  double decay() const { return decay_; }
  // The factor d of optimizer step `step` (1-based).
  double factor(int64_t step) const;
  // After optimizer step `step`: a ← d·a + (1 − d)·θ. Refused while swapped.
  void update(int64_t step);
  // Exchanges the averages and the live weights in place (twice: as before).
  void swap();
  bool swapped() const { return swapped_; }
  // Sets the averages to the parameters' current values (a run resumed from a checkpoint
  // that held none).
  void reset_to_weights();
  // (name, buffer) of each parameter's other copy: the averages, or while swapped the live
  // weights. The checkpoint writer stores them, the reader fills them.
  std::vector<std::pair<std::string, Tensor>> other_copies() const;

 private:
  struct Slot {
    std::string name;
    Var param;
    Tensor other;  // shaped like param
  };
  std::vector<Slot> slots_;
  double decay_;
  bool swapped_ = false;
};

DG_NAMESPACE_END
