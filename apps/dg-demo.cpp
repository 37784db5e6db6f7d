// dg-demo: trains a tiny two-layer network with the engine and prints its loss falling.
//
// A smoke test of the whole stack a newcomer can run in a second: Philox-seeded data, linear
// layers built from matmul + broadcast add, GELU, MSE, reverse-mode gradients and plain SGD with
// momentum. Exits non-zero if the loss did not fall to a quarter of its start.
#include <cxxopts.hpp>
#include <cmath>
#include <cstdio>

#include "autograd/ops.hpp"
#include "cli.hpp"
#include "tensor/threads.hpp"

using namespace dg;

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-demo", "Train a tiny MLP on y = sin(3·x0) + x1² with the DeepGesture engine");
  opts.add_options()("steps", "training steps", cxxopts::value<int>()->default_value("300"));
  cli::add_seed_option(opts, "random seed", "1");
  cli::add_threads_option(opts);
  const auto args = cli::parse(opts, argc, argv, {"[--steps N] [--seed S] [--threads N]", {"dg-demo --steps 300"},
                                                  "Exits with 1 if the loss did not fall to a quarter of its start."});
  cli::apply_threads_option(args);
  DG_USAGE_CHECK(args["steps"].as<int>() >= 1, "--steps must be >= 1, got ", args["steps"].as<int>());
  const int steps = args["steps"].as<int>();
  Generator gen(args["seed"].as<uint64_t>());

  // Data: x (256, 2) uniform in [-1, 1], y (256, 1).
  const int64_t n = 256, hidden = 32;
  Tensor x = Tensor::empty(Shape{n, 2}, "x");
  gen.uniform(x.data(), x.numel());
  for (int64_t i = 0; i < x.numel(); ++i) x[i] = 2 * x[i] - 1;
  Tensor y = Tensor::empty(Shape{n, 1}, "y");
  for (int64_t i = 0; i < n; ++i) y[i] = std::sin(3 * x[2 * i]) + x[2 * i + 1] * x[2 * i + 1];

  auto init = [&](Shape s, double scale, const char* name) {
    Tensor t = Tensor::empty(s, name);
    gen.normal(t.data(), t.numel());
    for (int64_t i = 0; i < t.numel(); ++i) t[i] *= static_cast<real>(scale);
    return Var::parameter(t);
  };
  std::vector<Var> params = {init({hidden, 2}, 1.0, "fc1.weight"), init({hidden}, 0.1, "fc1.bias"),
                             init({1, hidden}, 1.0 / std::sqrt(hidden), "fc2.weight"), init({1}, 0.0, "fc2.bias")};
  std::vector<Tensor> velocity;
  for (const Var& p : params) velocity.push_back(Tensor::zeros(p.shape()));

  const double lr = 0.05, momentum = 0.9;
  double first = 0, last = 0;
  Var xv(x);
  for (int step = 0; step <= steps; ++step) {
    Var h = gelu(linear(xv, params[0], params[1]));
    Var loss = mse_loss(linear(h, params[2], params[3]), y);
    last = loss.item();
    if (step == 0) first = last;
    if (step % 50 == 0 || step == steps) std::printf("step %4d  loss %.6f\n", step, last);
    if (step == steps) break;
    for (Var& p : params) p.zero_grad();
    loss.backward();
    for (size_t k = 0; k < params.size(); ++k) {
      Tensor& v = velocity[k];
      Tensor& w = params[k].value();
      const Tensor& g = params[k].grad();
      for (int64_t i = 0; i < w.numel(); ++i) {
        v[i] = static_cast<real>(momentum * v[i] + g[i]);
        w[i] -= static_cast<real>(lr * v[i]);
      }
    }
  }
  std::printf("loss fell from %.6f to %.6f (%.1f%% of the start)\n", first, last, 100.0 * last / first);
  return last < 0.25 * first ? 0 : 1;
}

int main(int argc, char** argv) { return cli::guarded("dg-demo", [&] { return run(argc, argv); }); }
