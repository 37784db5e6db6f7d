// Running the PyTorch references in tests/reference/ (optional: tests skip without them).
#pragma once
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace dgtest {

// Whether /usr/bin/python3 can import torch and h5py.
inline bool python_torch_available() {
  static const int rc = std::system("/usr/bin/python3 -c 'import torch, h5py' >/dev/null 2>&1");
  return rc == 0;
}

// Runs tests/reference/SCRIPT with ARGS on 2 threads; returns its exit status.
inline int run_python_reference(const std::string& script, const std::string& args) {
  const std::string cmd = std::string("OMP_WAIT_POLICY=PASSIVE OMP_NUM_THREADS=2 /usr/bin/python3 ") + DG_SOURCE_DIR +
                          "/tests/reference/" + script + " " + args;
  return std::system(cmd.c_str());
}

// A fresh directory under the build tree for one test's files.
inline std::string fresh_scratch_dir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(DG_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace dgtest

#define SKIP_WITHOUT_TORCH()                                                                           \
  do {                                                                                                 \
    if (!::dgtest::python_torch_available()) {                                                         \
      WARN("skipped: /usr/bin/python3 cannot import torch and h5py (install python3-torch, python3-h5py)"); \
      return;                                                                                          \
    }                                                                                                  \
  } while (0)
