// Central-difference checks of a module's parameter gradients (double build).
//
// f() runs the module and returns an output Var; the check contracts it with a fixed random
// weighting W, back-propagates once, then perturbs every parameter element in place and
// differentiates with the fourth-order stencil (8(f(+h) − f(−h)) − (f(+2h) − f(−2h))) / 12h:
// truncation O(h⁴) lets h be large (1e-3), which keeps round-off far below the tolerance even
// for the tiny gradients of attention query/key weights inside a whole model.
// Functions that draw random numbers must restart their generator inside f (so each
// evaluation sees the same dropout masks).
#pragma once
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <string>

#include "autograd/gradcheck.hpp"
#include "nn/module.hpp"

namespace dgtest {

// Worst relative error over every element of every parameter (floor: 1e-3 · max |numeric| of
// that parameter, or 1e-3), or over at most `max_per_param` evenly spaced elements of each.
inline GradCheckResult module_gradcheck(const Module& m, const std::function<Var()>& f, int64_t max_per_param = -1,
                                        double h = 1e-3) {
  Var out = f();
  const Tensor w = random_tensor(out.shape(), 4242, -1, 1, "W");
  auto contract = [&](const Tensor& o) {
    double s = 0;
    for (int64_t i = 0; i < o.numel(); ++i) s += o[i] * w[i];
    return s;
  };
  m.zero_grad();
  out.backward(w);
  GradCheckResult res;
  for (auto& [name, p] : m.named_parameters()) {
    Tensor& x = p.value();
    const Tensor g = p.grad();
    const int64_t n = x.numel();
    const int64_t stride = (max_per_param > 0 && n > max_per_param) ? n / max_per_param : 1;
    std::vector<std::pair<int64_t, double>> numeric;
    double gmax = 0;
    for (int64_t i = 0; i < n; i += stride) {
      const double orig = x[i];
      NoGradGuard ng;
      auto at = [&](double d) {
        x[i] = orig + d;
        return contract(f().value());
      };
      const double d1 = at(h) - at(-h), d2 = at(2 * h) - at(-2 * h);
      x[i] = orig;
      numeric.emplace_back(i, (8 * d1 - d2) / (12 * h));
      gmax = std::max(gmax, std::abs(numeric.back().second));
    }
    const double floor = 1e-3 * std::max(gmax, 1e-3);
    for (auto [i, num] : numeric) {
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

#define CHECK_MODULE_GRADIENTS(module, f, max_per_param, tol, ...)                          \
  do {                                                                                     \
    const auto _r = ::dgtest::module_gradcheck((module), (f), (max_per_param), ##__VA_ARGS__); \
    INFO("worst: " << _r.where);                                               \
    CHECK(_r.max_rel_error <= (tol));                                          \
  } while (0)

}  // namespace dgtest
