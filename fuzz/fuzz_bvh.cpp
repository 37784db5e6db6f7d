// BVH parser: any bytes either parse into a consistent Bvh or throw dg::Error.
#include <string_view>

#include "data/bvh.hpp"
#include "tensor/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const dg::Bvh b = dg::parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    // What the parser returns must hold together: the motion has frames x channels values, and
    // formatting it back must parse to the same shape.
    if (b.motion.size() != static_cast<size_t>(b.frames) * b.channels) __builtin_trap();
    const dg::Bvh again = dg::parse_bvh(dg::format_bvh(b), "again.bvh");
    if (again.frames != b.frames || again.channels != b.channels || again.joints.size() != b.joints.size())
      __builtin_trap();
  } catch (const dg::Error&) {
  }
  return 0;
}
