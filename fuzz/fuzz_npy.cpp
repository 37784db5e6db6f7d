// .npy reader: any bytes either read into an array whose size matches its shape, or throw dg::Error.
#include "fuzz_util.hpp"
#include "tensor/error.hpp"
#include "tensor/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const dgfuzz::InputFile in(data, size, ".npy");
  try {
    const dg::NpyArray a = dg::read_npy(in.path());
    if (static_cast<int64_t>(a.values.size()) != a.shape.numel()) __builtin_trap();
  } catch (const dg::Error&) {
  }
  return 0;
}
