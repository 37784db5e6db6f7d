#include "nn/init.hpp"

#include <cmath>

DG_NAMESPACE_BEGIN

void uniform_init(Tensor& t, double bound, Generator& gen) {
  gen.uniform(t.data(), t.numel());
  const real lo = static_cast<real>(-bound), width = static_cast<real>(2 * bound);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = lo + width * t[i];
}

void linear_weight_init(Tensor& weight, Generator& gen) {
  // kaiming_uniform_(a=√5): gain = √(2/(1+a²)) = √(1/3), bound = gain·√(3/fan_in) = 1/√fan_in.
  DG_CHECK(weight.ndim() == 2, "linear weight must be (out, in), got ", weight.describe());
  uniform_init(weight, 1.0 / std::sqrt(static_cast<double>(weight.dim(1))), gen);
}

void linear_bias_init(Tensor& bias, int64_t fan_in, Generator& gen) {
  uniform_init(bias, fan_in > 0 ? 1.0 / std::sqrt(static_cast<double>(fan_in)) : 0.0, gen);
}

void xavier_uniform_init(Tensor& weight, Generator& gen) {
  DG_CHECK(weight.ndim() == 2, "xavier init needs a 2-D weight, got ", weight.describe());
  uniform_init(weight, std::sqrt(6.0 / static_cast<double>(weight.dim(0) + weight.dim(1))), gen);
}

DG_NAMESPACE_END
