// Module: a named tree of parameters, as torch.nn.Module has it.
//
// A module registers its parameters and its submodules by name; named_parameters() walks the
// tree and yields dotted names ("seqTransEncoder.layers.0.linear1.weight") in registration
// order, exactly the PyTorch state_dict names a checkpoint uses. Submodules are members of
// their parent (registered by address), so modules are neither copyable nor movable.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "autograd/var.hpp"

DG_NAMESPACE_BEGIN

class Module {
 public:
  Module() = default;
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  std::vector<std::pair<std::string, Var>> named_parameters() const;
  std::vector<Var> parameters() const;
  int64_t parameter_count() const;
  // The parameter with this dotted name, or a dg::Error.
  Var parameter(const std::string& dotted_name) const;

  // Training mode switches dropout and condition masking; propagates to submodules.
  void train(bool on = true);
  void eval() { train(false); }
  bool training() const { return training_; }

  void zero_grad() const;

  // Packs every 2-D parameter (the Linear weights) for the inference GEMM, so repeated
  // forwards with fixed weights — the sampler's thousand steps — skip re-packing them in every
  // product. Idempotent and logically const: any write to a parameter drops its pack
  // (Tensor::pack_for_gemm). Returns the bytes the packs hold. Precision::BF16 packs them in
  // bf16 for the VDPBF16PS kernel (float32 where the CPU lacks it: effective_precision()); the
  // float32 values stay the parameters.
  int64_t pack_weights(Precision precision = Precision::Float32) const;
  // How many parameters hold a current pack.
  int64_t packed_weights() const;  // parameters are handles: their gradients are not the tree's structure

 protected:
  // Registers a trainable parameter (a leaf that wants gradients) and returns it.
  Var register_parameter(const std::string& name, Tensor value);
  void register_module(const std::string& name, Module& child);

 private:
  void collect(const std::string& prefix, std::vector<std::pair<std::string, Var>>& out) const;
  std::vector<std::pair<std::string, Var>> params_;
  std::vector<std::pair<std::string, Module*>> children_;
  bool training_ = true;
};

DG_NAMESPACE_END
