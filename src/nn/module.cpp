#include "nn/module.hpp"

#include <utility>

#include "tensor/packed_gemm.hpp"

DG_NAMESPACE_BEGIN

Var Module::register_parameter(const std::string& name, Tensor value) {
  for (const auto& [n, v] : params_) DG_CHECK(n != name, "parameter '", name, "' registered twice");
  Var p = Var::parameter(std::move(value));
  p.set_name(name);
  params_.emplace_back(name, p);
  return p;
}

void Module::register_module(const std::string& name, Module& child) {
  for (const auto& [n, m] : children_) DG_CHECK(n != name, "submodule '", name, "' registered twice");
  children_.emplace_back(name, &child);
  child.train(training_);
}

void Module::collect(const std::string& prefix, std::vector<std::pair<std::string, Var>>& out) const {
  for (const auto& [n, v] : params_) out.emplace_back(prefix + n, v);
  for (const auto& [n, m] : children_) m->collect(prefix + n + ".", out);
}

std::vector<std::pair<std::string, Var>> Module::named_parameters() const {
  std::vector<std::pair<std::string, Var>> out;
  collect("", out);
  return out;
}

std::vector<Var> Module::parameters() const {
  std::vector<Var> out;
  for (auto& [n, v] : named_parameters()) out.push_back(v);
  return out;
}

int64_t Module::parameter_count() const {
  int64_t n = 0;
  for (const auto& [name, v] : named_parameters()) n += v.numel();
  return n;
}

Var Module::parameter(const std::string& dotted_name) const {
  for (auto& [n, v] : named_parameters())
    if (n == dotted_name) return v;
  DG_FAIL("no parameter named '", dotted_name, "'");
}

void Module::train(bool on) {
  training_ = on;
  for (auto& [n, m] : children_) m->train(on);
}

void Module::zero_grad() const {
  for (auto& [n, v] : named_parameters()) v.zero_grad();
}

int64_t Module::pack_weights(Precision precision) const {
  int64_t bytes = 0;
  for (const auto& [n, v] : named_parameters()) {
    const Tensor& w = std::as_const(v).value();
    if (w.ndim() != 2 || w.numel() == 0) continue;
    w.pack_for_gemm(precision);
    bytes += w.packed()->bytes();
  }
  return bytes;
}

int64_t Module::packed_weights() const {
  int64_t n = 0;
  for (const auto& [name, v] : named_parameters()) n += std::as_const(v).value().packed() != nullptr;
  return n;
}

DG_NAMESPACE_END
