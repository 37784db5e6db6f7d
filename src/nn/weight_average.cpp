#include "nn/weight_average.hpp"

#include <algorithm>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

WeightAverage::WeightAverage(std::vector<std::pair<std::string, Var>> params, double decay) : decay_(decay) {
  DG_CHECK(decay > 0 && decay < 1, "weight average: the decay must be in (0, 1), got ", decay);
  for (auto& [name, p] : params) {
    Tensor copy = Tensor::empty(p.value().shape(), name + ".average");  // shaped like the parameter
    copy.copy_from(p.value());
    slots_.push_back({name, p, copy});
  }
}

double WeightAverage::factor(int64_t step) const {
  DG_CHECK(step >= 1, "weight average: steps count from 1, got ", step);
  return std::min(decay_, (1.0 + static_cast<double>(step)) / (10.0 + static_cast<double>(step)));
}

void WeightAverage::update(int64_t step) {
  DG_CHECK(!swapped_, "weight average: update() while the averages are in the model");
  const double f = factor(step);
  const real d = static_cast<real>(f), rest = static_cast<real>(1.0 - f);
  for (Slot& s : slots_) {
    const real* w = static_cast<const Tensor&>(s.param.value()).data();  // (numel,) reading keeps its packs
    real* a = s.other.data();                                              // (numel,)
    const int64_t n = s.other.numel();
    for (int64_t i = 0; i < n; ++i) a[i] = d * a[i] + rest * w[i];
  }
}

void WeightAverage::swap() {
  for (Slot& s : slots_) {
    Tensor w = s.param.value();
    real* pw = w.data();  // a write: drops the weight's cached packed copies
    std::swap_ranges(pw, pw + w.numel(), s.other.data());
  }
  swapped_ = !swapped_;
}

void WeightAverage::reset_to_weights() {
  DG_CHECK(!swapped_, "weight average: reset while the averages are in the model");
  for (Slot& s : slots_) s.other.copy_from(s.param.value());
}

std::vector<std::pair<std::string, Tensor>> WeightAverage::other_copies() const {
  std::vector<std::pair<std::string, Tensor>> out;
  for (const Slot& s : slots_) out.emplace_back(s.name, s.other);
  return out;
}

DG_NAMESPACE_END
