#include "nn/lr_schedule.hpp"

#include <cmath>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

LrDecay parse_lr_decay(const std::string& name, const std::string& where) {
  if (name == "constant") return LrDecay::Constant;
  if (name == "cosine") return LrDecay::Cosine;
  DG_FAIL(where, ": unknown learning-rate decay '", name, "' (constant | cosine)");
}

const char* lr_decay_name(LrDecay d) { return d == LrDecay::Cosine ? "cosine" : "constant"; }

double LrSchedule::factor(int64_t step) const {
  DG_CHECK(step >= 1, "learning-rate schedule: steps count from 1, got ", step);
  if (step <= warmup_steps) return static_cast<double>(step) / static_cast<double>(warmup_steps);
  if (decay == LrDecay::Constant) return 1.0;
  if (step >= steps) return final_fraction;
  const double progress = static_cast<double>(step - warmup_steps) / static_cast<double>(steps - warmup_steps);
  return final_fraction + (1.0 - final_fraction) * 0.5 * (1.0 + std::cos(M_PI * progress));
}

DG_NAMESPACE_END
