// The basic layers: Linear, LayerNorm, Dropout (PyTorch names and initialisation).
#pragma once
#include "nn/module.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

// y = x Wᵀ + b;  x (..., in) -> (..., out);  weight (out, in), bias (out,).
class Linear : public Module {
 public:
  Linear(int64_t in, int64_t out, Generator& init, bool bias = true);
  Var forward(const Var& x) const;
  int64_t in_features() const { return in_; }
  int64_t out_features() const { return out_; }
  Var weight, bias;

 private:
  int64_t in_, out_;
};

// Over the last axis, eps 1e-5; weight 1, bias 0.
class LayerNorm : public Module {
 public:
  explicit LayerNorm(int64_t width, double eps = 1e-5);
  Var forward(const Var& x) const;
  double eps() const { return eps_; }
  Var weight, bias;

 private:
  double eps_;
};

// Inverted dropout in training mode, identity in eval mode.
class Dropout : public Module {
 public:
  explicit Dropout(double p) : p_(p) {}
  Var forward(const Var& x, Generator& gen) const;
  double p() const { return p_; }

 private:
  double p_;
};

DG_NAMESPACE_END
