// The learning rate of each optimizer step: constant (the reference trains so), or a linear
// warm-up followed by a cosine decay to a final rate. A short run at a high rate ends with its
// weights still jumping from batch to batch; decaying the rate lets them settle. The rate is a
// function of the step number alone, so a resumed run continues on the same curve.
#pragma once
#include <cstdint>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

enum class LrDecay { Constant, Cosine };
LrDecay parse_lr_decay(const std::string& name, const std::string& where);  // "constant" | "cosine"
const char* lr_decay_name(LrDecay d);

// As a factor on the optimizer's own rate (train.lr), so that a default schedule changes nothing.
struct LrSchedule {
  LrDecay decay = LrDecay::Constant;
  double final_fraction = 0;  // cosine: the factor at step `steps` and after (train.lr_final / train.lr)
  int64_t warmup_steps = 0;   // linear ramp of the factor from 1/W to 1 over steps 1…W
  int64_t steps = 1;          // the run's last step (train.steps)

  // The factor of optimizer step `step` (1-based: the first update is step 1), with F the final
  // fraction, W the warm-up and S the steps:
  //   step ≤ W               step / W
  //   constant, step > W     1
  //   cosine, W < step < S   F + (1 − F) · ½(1 + cos(π (step − W) / (S − W)))
  //   cosine, step ≥ S       F
  double factor(int64_t step) const;
};

DG_NAMESPACE_END
