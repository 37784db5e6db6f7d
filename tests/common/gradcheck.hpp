// The one gradient check: central differences in double precision (the test areas that link
// deepgesture_f64, where real = double), for an op's inputs and a module's parameters alike.
//
// f() computes an output Var of any shape from the Vars under check. The check contracts it
// with a fixed random weighting W (loss = Σ out ⊙ W), so every entry of the Jacobian
// contributes, back-propagates once, then perturbs each element in place and differentiates
// with the fourth-order central stencil (8(L(+h) − L(−h)) − (L(+2h) − L(−2h))) / 12h: its
// truncation error is O(h⁴), so h can be large (1e-3), which keeps round-off far below the
// tolerance even for the tiny gradients of attention query/key weights inside a whole model.
// Keep kinks (smooth-L1's |d| = β) more than 2h away from the point.
// An f that draws random numbers must restart its generator on every call, so that each
// evaluation sees the same dropout masks.
#pragma once
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "autograd/var.hpp"
#include "common/random_tensor.hpp"

namespace dgtest {

static_assert(sizeof(dg::real) == 8, "gradient checks need the double build (deepgesture_f64)");

struct GradCheckResult {
  double max_rel_error = 0;
  std::string where;  // the worst element: which Var, which index, both gradients
};

struct GradCheckOptions {
  double h = 1e-3;
  int64_t max_per_var = -1;  // > 0: check only this many evenly spaced elements of each Var
  uint64_t weight_seed = 99;
};

// The worst relative error |a − n| / max(|a|, |n|, floor) over the checked elements, where
// a is backward()'s gradient, n the numerical one and floor = 1e-3 · max(largest |n| of that
// Var, 1e-3). Gradients accumulate into the Vars, so they start without one.
inline GradCheckResult gradcheck(const std::vector<std::pair<std::string, dg::Var>>& vars,
                                 const std::function<dg::Var()>& f, const GradCheckOptions& o = {}) {
  using dg::Tensor;
  for (const auto& nv : vars) {
    dg::Var v = nv.second;
    v.zero_grad();
  }
  dg::Var out = f();
  const Tensor w = random_uniform(out.shape(), o.weight_seed);
  auto loss_at = [&] {
    const Tensor y = f().value();
    double s = 0;
    for (int64_t i = 0; i < y.numel(); ++i) s += y[i] * w[i];
    return s;
  };
  out.backward(w);

  GradCheckResult res;
  for (const auto& [name, var] : vars) {
    dg::Var v = var;
    Tensor& x = v.value();
    const Tensor g = v.grad();
    const int64_t n = x.numel();
    const int64_t stride = (o.max_per_var > 0 && n > o.max_per_var) ? n / o.max_per_var : 1;
    std::vector<std::pair<int64_t, double>> numeric;
    double nmax = 0;
    for (int64_t i = 0; i < n; i += stride) {
      const double orig = x[i];
      dg::NoGradGuard no_grad;
      auto at = [&](double d) {
        x[i] = orig + d;
        return loss_at();
      };
      const double d1 = at(o.h) - at(-o.h), d2 = at(2 * o.h) - at(-2 * o.h);
      x[i] = orig;
      numeric.emplace_back(i, (8 * d1 - d2) / (12 * o.h));
      nmax = std::max(nmax, std::abs(numeric.back().second));
    }
    const double floor = 1e-3 * std::max(nmax, 1e-3);
    for (const auto& [i, num] : numeric) {
      const double a = g.defined() ? g[i] : 0.0;
      const double err = std::abs(a - num) / std::max({std::abs(a), std::abs(num), floor});
      if (err > res.max_rel_error) {
        res.max_rel_error = err;
        res.where = name + "[" + std::to_string(i) + "]: analytic " + std::to_string(a) + " numeric " +
                    std::to_string(num);
      }
    }
  }
  return res;
}

// An op's inputs: each tensor becomes a parameter ("input 0", "input 1", …) and f sees them.
inline GradCheckResult gradcheck(const std::function<dg::Var(const std::vector<dg::Var>&)>& f,
                                 const std::vector<dg::Tensor>& inputs, const GradCheckOptions& o = {}) {
  std::vector<dg::Var> vars;
  std::vector<std::pair<std::string, dg::Var>> named;
  for (size_t k = 0; k < inputs.size(); ++k) {
    vars.push_back(dg::Var::parameter(inputs[k].clone()));
    named.emplace_back("input " + std::to_string(k), vars.back());
  }
  return gradcheck(named, [&] { return f(vars); }, o);
}

}  // namespace dgtest

// CHECK_GRADIENTS(vars-or-f, f-or-inputs, tolerance[, options]): the check above, reported
// with its worst element.
#define CHECK_GRADIENTS(a, b, tol, ...)                                 \
  do {                                                                  \
    const auto _r = ::dgtest::gradcheck((a), (b), ##__VA_ARGS__);       \
    INFO("worst: " << _r.where);                                        \
    CHECK(_r.max_rel_error <= (tol));                                   \
  } while (0)
