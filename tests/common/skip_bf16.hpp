// Tests of the bf16 kernels skip, with a clear message, on a CPU without AVX512-BF16.
#pragma once
#include <catch2/catch.hpp>

#include "tensor/bf16.hpp"

#define SKIP_WITHOUT_BF16()                                                                          \
  do {                                                                                               \
    if (!::dg::bf16_supported()) {                                                                   \
      WARN("skipped: " << ::dg::precision_fallback_note(::dg::Precision::BF16)                       \
                       << " (the bf16 kernel needs AVX512-BF16; the float32 path is what runs here)"); \
      return;                                                                                        \
    }                                                                                                \
  } while (0)
