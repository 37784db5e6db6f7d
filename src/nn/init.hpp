// PyTorch's default initialisations, drawn from a seeded dg::Generator.
#pragma once
#include "tensor/rng.hpp"
#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

// U(−bound, bound).
void uniform_init(Tensor& t, double bound, Generator& gen);
// kaiming_uniform_(a = √5) of a (out, in) weight: bound = 1/√in (nn.Linear's weight).
void linear_weight_init(Tensor& weight, Generator& gen);
// nn.Linear's bias: U(±1/√fan_in).
void linear_bias_init(Tensor& bias, int64_t fan_in, Generator& gen);
// xavier_uniform_ of a 2-D (out, in) weight: bound = √(6 / (in + out)).
void xavier_uniform_init(Tensor& weight, Generator& gen);

DG_NAMESPACE_END
