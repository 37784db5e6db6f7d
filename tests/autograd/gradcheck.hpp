// Central-difference gradient checks in double precision (the autograd tests link
// deepgesture_f64, where real = double).
//
// f maps input Vars to an output Var of any shape; the check contracts the output with a fixed
// random weighting W (loss = Σ out ⊙ W) so that every entry of the Jacobian contributes, then
// compares ∂loss/∂input from backward() with (loss(x + h) − loss(x − h)) / 2h for each element.
#pragma once
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "autograd/ops.hpp"

namespace dgtest {

using namespace dg;
static_assert(sizeof(real) == 8, "gradient checks need the double build (deepgesture_f64)");

inline Tensor random_tensor(const Shape& shape, uint64_t seed, double lo = -1, double hi = 1,
                            const std::string& name = "x") {
  Generator g(seed);
  Tensor t = Tensor::empty(shape, name);
  g.uniform(t.data(), t.numel());
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = lo + (hi - lo) * t[i];
  return t;
}

struct GradCheckResult {
  double max_rel_error = 0;
  std::string where;
};

// Returns the worst relative error |a − n| / max(|a|, |n|, floor) over every input element,
// where floor = 1e-3 · (largest numerical gradient magnitude of that input, or 1).
inline GradCheckResult gradcheck(const std::function<Var(const std::vector<Var>&)>& f,
                                 const std::vector<Tensor>& inputs, double h = 1e-6, uint64_t seed = 99) {
  std::vector<Var> vars;
  for (const Tensor& t : inputs) vars.push_back(Var::parameter(t.clone()));
  Var out = f(vars);
  const Tensor w = random_tensor(out.shape(), seed, -1, 1, "W");
  auto contract = [&](const Tensor& o) {
    double s = 0;
    for (int64_t i = 0; i < o.numel(); ++i) s += o[i] * w[i];
    return s;
  };
  out.backward(w);

  GradCheckResult res;
  for (size_t k = 0; k < vars.size(); ++k) {
    Tensor& x = vars[k].value();
    std::vector<double> numeric(x.numel());
    double gmax = 0;
    for (int64_t i = 0; i < x.numel(); ++i) {
      const double orig = x[i];
      NoGradGuard ng;
      x[i] = orig + h;
      const double lp = contract(f(vars).value());
      x[i] = orig - h;
      const double lm = contract(f(vars).value());
      x[i] = orig;
      numeric[i] = (lp - lm) / (2 * h);
      gmax = std::max(gmax, std::abs(numeric[i]));
    }
    const double floor = 1e-3 * std::max(gmax, 1.0);
    const Tensor& g = vars[k].grad();
    for (int64_t i = 0; i < x.numel(); ++i) {
      const double a = g.defined() ? g[i] : 0.0;
      const double err = std::abs(a - numeric[i]) / std::max({std::abs(a), std::abs(numeric[i]), floor});
      if (err > res.max_rel_error) {
        res.max_rel_error = err;
        res.where = "input " + std::to_string(k) + " element " + std::to_string(i) + ": analytic " +
                    std::to_string(a) + " numeric " + std::to_string(numeric[i]);
      }
    }
  }
  return res;
}

#define CHECK_GRADIENTS(f, inputs, tol)                         \
  do {                                                          \
    const auto _r = ::dgtest::gradcheck((f), (inputs));         \
    INFO("worst: " << _r.where);                                \
    CHECK(_r.max_rel_error <= (tol));                           \
  } while (0)

}  // namespace dgtest
