// Shared by the float model tests: configurations, random inputs, scratch files, the reference.
#pragma once
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "nn/denoiser.hpp"
#include "common/tensor_compare.hpp"
#include "common/test_configs.hpp"
#include "common/python_reference.hpp"

namespace mtest {
using namespace dg;

// scale · N(0, 1) values from Generator(seed).
inline Tensor random_tensor(const Shape& shape, uint64_t seed, double scale = 1) {
  Tensor t = dgtest::normal_tensor(shape, seed);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<real>(scale * t[i]);
  return t;
}


using dgtest::random_input;

// A fresh directory under the build tree for one test's files.
inline std::string scratch_dir(const std::string& name) { return dgtest::fresh_scratch_dir(name); }

// Whether /usr/bin/python3 can import torch and h5py (the reference is optional).
inline bool reference_available() { return dgtest::python_torch_available(); }

// Runs tests/reference/denoiser_ref.py; returns its exit status.
inline int run_reference(const std::string& args) {
  const std::string cmd = std::string("OMP_WAIT_POLICY=PASSIVE /usr/bin/python3 ") + DG_SOURCE_DIR +
                          "/tests/reference/denoiser_ref.py --threads 2 " + args;
  return std::system(cmd.c_str());
}

#define SKIP_WITHOUT_REFERENCE()                                                                         \
  do {                                                                                                   \
    if (!::mtest::reference_available()) {                                                               \
      WARN("skipped: /usr/bin/python3 cannot import torch and h5py (install python3-torch, python3-h5py)"); \
      return;                                                                                            \
    }                                                                                                    \
  } while (0)

}  // namespace mtest
